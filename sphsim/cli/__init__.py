"""The command line: click commands that parse, call the library and report; nothing else.

`commands`: the `sphsim` group and its commands; `run_scene`: `sphsim run` and `sphsim collide`
(a scene run with its lock, signals, figure and movie); `common`: one-line errors and their
exit status, shared by every command. `sphsim` (the console script) is `entry`; `python -m
sphsim.cli` runs it too.

The top layer: may import any of sphsim.
"""
from sphsim.cli.commands import entry, main

__all__ = ["entry", "main"]
