"""Smoothing schemes: how h is found, behind one small interface (the SWIFT scheme-folder idea).

A scheme module provides, for the generated drivers (sphsim/scheme.py):
  density_source(dim, traversal)  the source of `density(...)`, its pair loop built by traversal
  pair_source(dim)                {args, setup, per_i, body, finish, gradients, guard}: the
                                  accelerations driver's smoothing pieces; body computes
                                  w, Fi, Fj (or F) and h for the pair, inside `guard` if given
  OMEGA                           the factor P_rho2 carries (" * S.omega[i]" or "")
and, at run time, a class `Smoothing(scene, derived, kernel_module)` with
  density(module, S, overwritten, dt) -> (S re-ordered with rho (and h, Omega) filled in,
                                           the arguments the accelerations driver takes after S)
  report                          a one-line account of particles whose h did not settle, or None
  timings                         seconds spent, by phase (neighbours, density)
The fixed scheme is the default; an effect with STAGE "smoothing" names its own (SCHEME).
"""
import importlib

from sphsim import physics

FIXED = "sphsim.smoothing.fixed"


def scheme_module(effect_names):
    """The smoothing scheme of a scene's effects: the one a smoothing effect names, else fixed h."""
    names = [name for name in effect_names if name in physics.SMOOTHING_EFFECTS]
    if len(names) > 1:
        raise ValueError(f"effects: at most one smoothing-length scheme, got {names}")
    if not names:
        return importlib.import_module(FIXED)
    return importlib.import_module(physics.effect_module(names[0]).SCHEME)
