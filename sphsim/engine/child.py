"""Child processes (compile servers, the figure helper) that import the sphsim this process did.

`python -m sphsim.engine.compiler` puts the working directory first on sys.path, so a run started in a
clone of the repository with sphsim installed from it (`pip install .`, as the README's Quick
Start does) gave its children the clone's copy: the compile servers compiled functions of other
files than the run then looked up in numba's cache, and the run compiled them all again itself
(found: a cold `sphsim run configs/collapse.yaml` took 5.5-5.9 s that way, 3.5-4.7 s from
elsewhere, and its first run was no longer bitwise its second). A child started with `command`
gets this process's sys.path before it imports anything.
"""
import json
import os
import sys

_PATH = "SPHSIM_CHILD_SYS_PATH"


def command(module, env=None):
    """(argv, env) that run `module` as __main__ in a child importing what this process imports."""
    code = (f"import json, os, runpy, sys; sys.path[:] = json.loads(os.environ[{_PATH!r}]); "
            f"runpy.run_module({module!r}, run_name='__main__', alter_sys=True)")
    env = dict(os.environ if env is None else env)
    env[_PATH] = json.dumps([os.path.abspath(entry) for entry in sys.path])
    return [sys.executable, "-c", code], env
