"""`python -m sphsim`: the `sphsim` command (as `python -m sphsim.cli`)."""
from sphsim.cli.commands import entry

if __name__ == "__main__":
    entry()
