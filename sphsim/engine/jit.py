"""The one place numba options live.

fastmath leaves out ``nnan`` and ``ninf`` so that NaN/Inf checks after a step still work;
``error_model='numpy'`` turns a division by zero into inf/nan (caught by those checks)
instead of a per-division branch in the hot loops.

Two decorators:

- ``jit``: loop drivers and other entry points, ``cache=True``: compiled once per machine,
  loaded in milliseconds afterwards. ``jit(parallel=True)`` gives a `Twins`: the parallel
  function and a serial one from the same source, the serial one run whenever numba has one
  thread.
- ``jit_term``: kernels and physics terms. They are compiled into (and cached with) the
  drivers that call them, so they keep no cache of their own: a cache index of their own would
  pickle their NamedTuple parameter types, and a later edit of those types would make numba
  crash loading the stale index instead of recompiling.
"""
import types

import numba

from sphsim.engine.compiler import install

FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})


def _decorator(fn, exact=False, **options):
    options.update(fastmath=False if exact else set(FASTMATH), error_model="numpy")
    if fn is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(fn)


def jit(fn=None, *, parallel=False, exact=False):
    """numba.njit with the project's options and the on-disk cache; @jit or @jit(parallel=True).
    Compiled through sphsim.engine.compiler, so even the first process runs the code from the cache.
    exact=True: no fastmath at all, for functions whose float comparisons must come out the same
    in every function that makes them (FMA contraction rounds differently in a vectorised loop
    and a scalar one)."""
    def wrap(f):
        return Twins(f, exact) if parallel else install(_decorator(f, exact=exact, cache=True))
    return wrap if fn is None else wrap(fn)


class Twins:
    """A prange loop compiled twice: `parallel` (numba's parfor lowering) and `serial` (prange
    read as range), each cached under its own name (qualname + ".parallel" / ".serial").

    Why: parfor lowering is most of a cold start's compile time (collapse scene, in-process,
    empty caches: 17.2 s of compiling with parallel=True against 7.4 s without), and at one
    thread the parallel code is the same arithmetic behind a thread-pool launch. Runs below
    sphsim.run.threads.SERIAL_BELOW particles use one thread, so a first small run compiles only
    the serial twins. The per-element arithmetic is the same, so one and two threads give the
    same bits (tests/test_collapse.py, test_hard_cases.py and test_smoothing.py compare them).

    A loop body that LLVM may re-associate (fastmath reassoc) differently in the two contexts
    goes into a function of its own that both call, as the force loop does (sphsim.engine.scheme.BLOCK):
    written inline there, its pair sums differed between the twins by 1e-15."""

    def __init__(self, fn, exact=False):
        self.py_func = fn
        self.__name__, self.__qualname__, self.__doc__ = fn.__name__, fn.__qualname__, fn.__doc__
        self.__module__ = fn.__module__
        self.parallel = install(_decorator(_renamed(fn, "parallel"), exact=exact, cache=True, parallel=True))
        self.serial = install(_decorator(_renamed(fn, "serial"), exact=exact, cache=True, parallel=False))

    def pick(self):
        """The twin for the calling thread's numba thread count."""
        return self.serial if numba.get_num_threads() == 1 else self.parallel

    def __call__(self, *args):
        return self.pick()(*args)


def _renamed(fn, suffix):
    """A copy of fn whose qualname ends in .suffix (numba names its cache files by qualname;
    sphsim.engine.compiler's servers find the twin by walking the qualname: module.fn.suffix)."""
    twin = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__, fn.__defaults__, fn.__closure__)
    twin.__qualname__ = f"{fn.__qualname__}.{suffix}"
    twin.__module__ = fn.__module__
    twin.__doc__ = fn.__doc__
    return twin


def jit_term(fn):
    """numba.njit for kernels and terms: inlined into cached drivers, no cache of its own."""
    return _decorator(fn, cache=False)


def jit_inline(fn):
    """jit_term inlined by numba itself (inline='always') into every caller: for small functions
    called in a hot loop with many array arguments, where a call passes each array as some
    seven values and LLVM would not inline it (measured in the gravity walk: 220 ns a call
    against 46 ns of arithmetic)."""
    return _decorator(fn, cache=False, inline="always")
