"""Dimensionless SPH kernels in q = r/h.

Each kernel is one module with::

  SUPPORT   support radius in units of h (W = 0 for q >= SUPPORT)
  SIGMA     normalisation (1D, 2D, 3D): W(r, h) = SIGMA[d-1] h^-d f(q)
  w_dwq(q)  jitted, returns (f(q), f'(q)/q). Returning f'/q (computed without a division)
            keeps grad W = SIGMA h^-(d+2) (f'/q) (x_i - x_j) finite at r = 0 (coincident particles).
  W_DWQ     optional {dim: function name} where a dimension needs another shape (Wendland 1D).
  NAME_all  optional: the same function without branches, which loops that evaluate every
            candidate (fixed h) use in its place in the dimensions BRANCH_FREE_DIMS names
            (they vectorise; see kernels/cubic.py).

A new kernel is one module and one line in KERNELS.

May import: `sphsim.engine.jit` only; nothing of the physics, the smoothing schemes or the
loops (an import-linter contract in pyproject.toml).
"""
import importlib

KERNELS = {
    "cubic_spline": "sphsim.engine.kernels.cubic",
    "gaussian": "sphsim.engine.kernels.gaussian",
    "truncated_gaussian": "sphsim.engine.kernels.truncated_gaussian",
    "lucy": "sphsim.engine.kernels.lucy",
    "wendland_c2": "sphsim.engine.kernels.wendland_c2",
    "wendland_c4": "sphsim.engine.kernels.wendland_c4",
    "wendland_c6": "sphsim.engine.kernels.wendland_c6",
}


def kernel_module(name):
    """The module implementing kernel `name` (a key of KERNELS)."""
    return importlib.import_module(KERNELS[name])


def function_name(module, dim, every_candidate=False):
    """Name of the w_dwq function the kernel uses in `dim` dimensions (every_candidate: in loops
    that evaluate it for every candidate, its branch-free form where it has one)."""
    name = getattr(module, "W_DWQ", {}).get(dim, "w_dwq")
    branch_free = every_candidate and dim in getattr(module, "BRANCH_FREE_DIMS", ())
    return name + "_all" if branch_free and hasattr(module, name + "_all") else name


def kernel_function(name, dim):
    """The jitted (f, f'/q) function of kernel `name` in `dim` dimensions."""
    module = kernel_module(name)
    return getattr(module, function_name(module, dim))
