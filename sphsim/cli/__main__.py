"""`python -m sphsim.cli`: the `sphsim` command."""
from sphsim.cli.commands import entry

if __name__ == "__main__":
    entry()
