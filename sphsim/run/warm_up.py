"""Warm-up: what a scene's first force evaluation will compile, found before it runs and handed to
the compile servers (sphsim.engine.compiler), two at a time.

`warm_up(scene)` builds the scene's Forces on a few particles and runs one evaluation with every
jitted function of sphsim swapped for its Python original (milliseconds), recording the argument
types each cached dispatcher is called with; the servers compile the ones numba's cache lacks
while this process readies numba to load them. It lives above the engine because it needs a
scene and a force evaluation, and the compile service below needs neither.
"""
import os
import sys
import warnings

import numpy as np
from numba.core.registry import CPUDispatcher

from sphsim.engine import compiler
from sphsim.engine.forces import Forces
from sphsim.engine.jit import Twins
from sphsim.engine.neighbours import cell_list, tree
from sphsim.engine.particles import new_particles
from sphsim.scene.registry import derive


def cold_machine():
    """Whether this machine has never cached any of sphsim's neighbour search (not merely a
    scene it has not run yet), for the thread count now set: a first run's compile is coming."""
    if compiler.off():
        return False
    return not (_indexed(cell_list, every=False) or _indexed(tree, every=False))


def warm_up(scene, servers=2):
    """Compile, two at a time in servers, what one force evaluation of `scene` needs and the
    cache lacks. An optimisation only: whatever it misses compiles on first call as usual."""
    if compiler.off():
        return
    # A cold machine starts its servers now; a warm one waits for the sketch, so that it never
    # starts servers it does not use.
    cold = cold_machine()
    if cold:
        compiler.start_servers(servers)   # a cold machine: start the servers now, they import while we look
    try:
        forces, state = _sketch(scene)
    except Exception:   # a scene this sketch cannot build: compiled on first call instead
        return
    if not cold and _indexed(sys.modules[forces.module.__name__]):
        return   # a warm machine: the odd missing signature is compiled on first call
    jobs = [job for job in _signatures(forces, state) if not compiler.is_cached(*job)]
    if jobs:
        compiler.compile_elsewhere(jobs, servers=min(servers, os.cpu_count() or 1))


def _indexed(module, every=True):
    """Whether every (or, every=False, any) cached dispatcher of `module` has an index in
    numba's cache, for the thread count now set (sphsim.engine.jit.Twins)."""
    found = [obj.pick() if isinstance(obj, Twins) else obj for obj in vars(module).values()]
    found = [obj for obj in found if isinstance(obj, CPUDispatcher) and "compile" in vars(obj)]
    return (all if every else any)(os.path.exists(d._cache._cache_file._index_path) for d in found)


def _sketch(scene, n=8):
    """The scene's Forces and a state of n particles within a smoothing length of the origin."""
    derived = derive(scene)
    x = np.zeros((3, n))
    x[:scene.dim] = np.random.default_rng(0).uniform(-derived.h, derived.h, (scene.dim, n))
    state = new_particles(x, np.zeros((3, n)), np.full(n, derived.mass / n), derived.h, u=np.ones(n))
    return Forces(scene, derived), state


def _signatures(forces, state):
    """(dispatcher, argument types) of every cached jitted call one force evaluation makes,
    found by running it with every jitted function's Python original (a few milliseconds)."""
    calls = {}
    try:
        with _python_mode(calls), np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            forces(state, follow=(np.zeros_like(state.v),))   # as the integrator calls it
    except Exception:   # stopped part way: what it found so far is still worth compiling
        pass
    return list(calls.values())


class _python_mode:
    """Every module-level jitted function of sphsim (and its generated modules) runs as plain
    Python while inside; the cached ones record their argument types in `calls`."""

    def __init__(self, calls):
        self.calls, self.saved = calls, []

    def __enter__(self):
        for module in [m for name, m in sys.modules.items() if name.startswith("sphsim")]:
            for name, obj in list(vars(module).items()):
                if isinstance(obj, Twins):
                    self.saved.append((module, name, obj))
                    setattr(module, name, self._recorder(obj.pick))
                elif isinstance(obj, CPUDispatcher):
                    self.saved.append((module, name, obj))
                    setattr(module, name, self._recorder(lambda d=obj: d) if "compile" in vars(obj) else obj.py_func)
        return self

    def _recorder(self, pick):
        """A stand-in that records the argument types of the dispatcher pick() gives at call time
        (a Twins' twin follows the thread count then) and runs its Python original."""
        def call(*args):
            dispatcher = pick()
            types_ = tuple(dispatcher.typeof_pyval(a) for a in args)
            self.calls.setdefault((id(dispatcher), types_), (dispatcher, types_))
            return dispatcher.py_func(*args)
        return call

    def __exit__(self, *exc):
        for module, name, obj in self.saved:
            setattr(module, name, obj)
