"""Compilation that gives the first run the machine code of every later run, and starts sooner.

Bitwise: numba's freshly compiled code and the code it writes to (and later loads from) its
on-disk cache can differ in the last bit (measured: accelerations by 3e-15 after 50 collapse
steps). Loading the cached copy back in the process that compiled it does not help: the JIT
resolves the symbols to the fresh code it already holds. So a process never compiles a cached
dispatcher (sphsim._jit.jit) itself: on a cache miss it asks a compile server, a child process
that compiles and writes numba's cache, then loads the result from the cache like any later
process. The first run on a machine executes the same machine code as every run after it.

Sooner: compiling is most of a cold first run (collapse scene, one thread: eight dispatchers,
all serial twins, sphsim._jit.Twins). `warm_up(scene)` finds every signature one force
evaluation needs by running it on a few particles with the jitted functions swapped for their
Python originals (milliseconds), then has two servers compile them at once while this process
readies numba to load them.

SPHSIM_COMPILE=inprocess turns all of this off (numba's own behaviour).
"""
import atexit
import importlib
import importlib.util
import os
import pickle
import subprocess
import sys
import threading
import types

from numba.core import sigutils

_SERVER_FLAG = "SPHSIM_COMPILE_SERVER"
_servers = []
_lock = threading.Lock()   # one conversation with the servers at a time (threads may compile)


def install(dispatcher):
    """Route this cached dispatcher's compilations through compile_through_cache."""
    if not _off():
        dispatcher.compile = types.MethodType(compile_through_cache, dispatcher)
    return dispatcher


def compile_through_cache(dispatcher, sig):
    """Dispatcher.compile that runs the code from numba's cache, compiled by a server if missing."""
    args, _ = sigutils.normalize_signature(sig)
    if tuple(args) not in dispatcher.overloads and not is_cached(dispatcher, tuple(args)):
        compile_elsewhere([(dispatcher, tuple(args))])
    return type(dispatcher).compile(dispatcher, sig)   # loads from the cache (or, failing that, compiles)


def is_cached(dispatcher, args):
    """Whether numba's on-disk index has these argument types (True where there is no cache)."""
    cache = dispatcher._cache
    try:
        key = cache._index_key(args, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except (AttributeError, OSError):
        return True


def compile_elsewhere(jobs, servers=1):
    """Compile (dispatcher, argument types) jobs in `servers` compile servers at once."""
    requests = [r for r in map(_request, jobs) if r is not None]
    with _lock:
        pool = _pool(min(servers, len(requests)))
        if pool:
            _share(requests, pool)


def _share(requests, pool):
    """Send each server its share (by expected compile time) and wait for all of them."""
    shares, loads = [[] for _ in pool], [0.0] * len(pool)
    for weight, request in sorted(((_weight(r), r) for r in requests), key=lambda wr: -wr[0]):
        n = loads.index(min(loads))   # heaviest first onto the least loaded server
        shares[n].append(request)
        loads[n] += weight
    for server, share in zip(pool, shares):
        server.send(share)
    _ready_to_load()
    for server in pool:
        server.receive()


def _ready_to_load():
    """What loading from the cache will need anyway, done while the servers compile: numba's
    target context loads its registries (~0.7 s of imports) before it can load any code."""
    from numba.core.registry import cpu_target

    cpu_target.target_context.refresh()


# Relative compile cost of serial twins, measured in the servers on the collapse scene (2D, numba
# 0.68.1, seconds on a slow day): only used to share the work between servers, so a function not
# named here gets the typical helper's. Parfor lowering makes a parallel twin about 2.5x dearer.
_COMPILE_SECONDS = {"accelerations": 2.2, "_dense_cells": 1.9, "density": 1.0, "equation_of_state": 1.0,
                    "_bounds": 0.8, "_gather_carried": 0.5, "_dense_keys": 0.5, "_gather_rows": 0.25}
_PARALLEL_COST = 2.5


def _weight(request):
    name, _, twin = request[2].partition(".")
    return _COMPILE_SECONDS.get(name, 0.4) * (_PARALLEL_COST if twin == "parallel" else 1.0)


def _request(job):
    dispatcher, args = job
    module = sys.modules.get(dispatcher.py_func.__module__)
    try:
        request = (module.__name__, getattr(module, "__file__", None), dispatcher.py_func.__qualname__, args)
        pickle.dumps(request)
        return request
    except Exception:   # an argument type that does not pickle: compiled here, as numba would
        return None


class _Server:
    """A child process that compiles what it is sent and writes numba's cache."""

    def __init__(self):
        from sphsim.child import command

        argv, env = command("sphsim.compile", dict(os.environ, **{_SERVER_FLAG: "1"}))
        # A session of its own: a terminal's Ctrl-C reaches the run, which reports it in one line
        # and ends its servers (close), not the servers, which printed tracebacks.
        self.proc = subprocess.Popen(argv, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     start_new_session=True)
        self.busy = False

    def send(self, requests):
        try:
            pickle.dump(requests, self.proc.stdin)
            self.proc.stdin.flush()
            self.busy = True
        except OSError:
            self.busy = False

    def receive(self):
        if self.busy:
            self.busy = False
            try:
                pickle.load(self.proc.stdout)
            except (EOFError, OSError, pickle.UnpicklingError):
                pass   # the server died: the dispatcher compiles in this process instead

    def close(self):
        if self.busy:   # this process is ending mid-compile (a signal): nothing waits for it
            self.proc.kill()
        try:
            self.proc.stdin.close()
            self.proc.wait(timeout=10)
        except (OSError, subprocess.TimeoutExpired):
            self.proc.kill()


def _pool(n):
    """n running servers (fewer where processes cannot be started)."""
    _servers[:] = [s for s in _servers if s.proc.poll() is None]
    try:
        while len(_servers) < n:
            _servers.append(_Server())
    except OSError:
        pass
    return _servers[:n]


@atexit.register
def _close_servers():
    for server in _servers:
        server.close()


def _off():
    """No compile servers: numba's own behaviour asked for, or this is a server."""
    return os.environ.get("SPHSIM_COMPILE") == "inprocess" or bool(os.environ.get(_SERVER_FLAG))


def cold_machine():
    """Whether this machine has never cached any of sphsim's neighbour search (not merely a
    scene it has not run yet), for the thread count now set: a first run's compile is coming."""
    if _off():
        return False
    from sphsim.neighbours import cell_list, tree

    return not (_indexed(cell_list, every=False) or _indexed(tree, every=False))


def warm_up(scene, servers=2):
    """Compile, two at a time in servers, what one force evaluation of `scene` needs and the
    cache lacks. An optimisation only: whatever it misses compiles on first call as usual."""
    if _off():
        return
    # A cold machine starts its servers now; a warm one waits for the sketch, so that it never
    # starts servers it does not use.
    cold = cold_machine()
    if cold:
        with _lock:
            _pool(servers)   # a cold machine: start the servers now, they import while we look
    try:
        forces, state = _sketch(scene)
    except Exception:   # a scene this sketch cannot build: compiled on first call instead
        return
    if not cold and _indexed(sys.modules[forces.module.__name__]):
        return   # a warm machine: the odd missing signature is compiled on first call
    jobs = [job for job in _signatures(forces, state) if not is_cached(*job)]
    if jobs:
        compile_elsewhere(jobs, servers=min(servers, os.cpu_count() or 1))


def _indexed(module, every=True):
    """Whether every (or, every=False, any) cached dispatcher of `module` has an index in
    numba's cache, for the thread count now set (sphsim._jit.Twins)."""
    from numba.core.registry import CPUDispatcher

    from sphsim._jit import Twins

    found = [obj.pick() if isinstance(obj, Twins) else obj for obj in vars(module).values()]
    found = [obj for obj in found if isinstance(obj, CPUDispatcher) and "compile" in vars(obj)]
    return (all if every else any)(os.path.exists(d._cache._cache_file._index_path) for d in found)


def _sketch(scene, n=8):
    """The scene's Forces and a state of n particles within a smoothing length of the origin."""
    import numpy as np

    from sphsim.forces import Forces
    from sphsim.particles import new_particles
    from sphsim.scenes import scene_module

    derived = scene_module(scene.scene).derive(scene)
    x = np.zeros((3, n))
    x[:scene.dim] = np.random.default_rng(0).uniform(-derived.h, derived.h, (scene.dim, n))
    state = new_particles(x, np.zeros((3, n)), np.full(n, derived.mass / n), derived.h, u=np.ones(n))
    return Forces(scene, derived), state


def _signatures(forces, state):
    """(dispatcher, argument types) of every cached jitted call one force evaluation makes,
    found by running it with every jitted function's Python original (a few milliseconds)."""
    import warnings

    import numpy as np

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
        from numba.core.registry import CPUDispatcher

        from sphsim._jit import Twins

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


def _dispatcher(module_name, path, qualname):
    if module_name not in sys.modules:
        try:
            importlib.import_module(module_name)
        except ImportError:   # a generated scheme module: imported from its file, as sphsim.scheme does
            spec = importlib.util.spec_from_file_location(module_name, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[module_name] = module
            spec.loader.exec_module(module)
    obj = sys.modules[module_name]
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


def serve():
    """The compile server's loop: lists of requests in on stdin, one reply per list on stdout."""
    replies = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)   # whatever compiling prints goes to stderr, not into the replies
    requests = os.fdopen(0, "rb")
    while True:
        try:
            batch = pickle.load(requests)
        except EOFError:   # the run is done with us: every cache file is written and closed, so
            os._exit(0)    # end now rather than spend 0.5 s tearing numba down while it waits
        errors = []
        for module_name, path, qualname, args in batch:
            try:
                _dispatcher(module_name, path, qualname).compile(args)
            except Exception as err:   # reported back; the parent then compiles it itself
                errors.append(f"{qualname}: {err}")
        pickle.dump(errors, replies)
        replies.flush()


if __name__ == "__main__":
    serve()
