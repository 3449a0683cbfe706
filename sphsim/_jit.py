"""The one place numba options live.

fastmath leaves out ``nnan`` and ``ninf`` so that NaN/Inf checks after a step still work;
``error_model='numpy'`` turns a division by zero into inf/nan (caught by those checks)
instead of a per-division branch in the hot loops.

Two decorators:
- ``jit``: loop drivers and other entry points, ``cache=True``: compiled once per machine,
  loaded in milliseconds afterwards.
- ``jit_term``: kernels and physics terms. They are compiled into (and cached with) the
  drivers that call them, so they keep no cache of their own: a cache index of their own would
  pickle their NamedTuple parameter types, and a later edit of those types would make numba
  crash loading the stale index instead of recompiling.
"""
import numba

FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})


def _decorator(fn, **options):
    options.update(fastmath=set(FASTMATH), error_model="numpy")
    if fn is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(fn)


def jit(fn=None, *, parallel=False):
    """numba.njit with the project's options and the on-disk cache; @jit or @jit(parallel=True).
    Compiled through sphsim.compile, so even the first process runs the code from the cache."""
    from sphsim.compile import install

    if fn is None:
        return lambda f: install(_decorator(f, cache=True, parallel=parallel))
    return install(_decorator(fn, cache=True, parallel=parallel))


def jit_term(fn):
    """numba.njit for kernels and terms: inlined into cached drivers, no cache of its own."""
    return _decorator(fn, cache=False)
