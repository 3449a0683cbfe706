"""Smoothing schemes: how h is found, behind one small interface (the SWIFT scheme-folder idea).

A scheme module provides, for the generated drivers (sphsim/engine/scheme.py)::

  density_source(dim, traversal)  the source of `density(...)`, its pair loop built by traversal
  pair_source(dim)                {args, setup, per_i, body, finish, gradients, guard}: the
                                  accelerations driver's smoothing pieces; body computes
                                  w, Fi, Fj (or F) and h for the pair; `guard` (or None),
                                  whether a pair is inside a support, is tested only where
                                  a term keeps a signal speed (sphsim.engine.scheme);
                                  corrected_w, the expressions of W(r_ij, h_i) and
                                  W(r_ij, h_j) in body, for the corrected gradients
  OMEGA                           the factor P_rho2 carries (" * S.omega[i]" or "")
  EXTRA_BYTES (optional)          {dim: bytes a particle} it keeps beyond the state

and, at run time, a class `Smoothing(scene, derived, kernel_module)` with::

  density(module, S, overwritten, dt) -> (S with rho (and h, Omega) filled in, re-ordered
                                           for the search or, where the last search still
                                           serves, the same state; the arguments the
                                           accelerations driver takes after S)
  last_order                      the order of the last re-ordering, or None if it kept S's
  report                          a one-line account of particles whose h did not settle, or None
  timings                         seconds spent, by phase (neighbours, density)

The fixed scheme is the default; an effect with STAGE "smoothing" names its own (SCHEME).

May import: the neighbour search, the physics registry, the loop drivers' traversal
(`sphsim.engine.scheme`), `sphsim.engine.particles` and `sphsim.engine.jit`.
"""
import importlib

import numpy as np
from numba import prange

from sphsim.engine import physics
from sphsim.engine.jit import jit

FIXED = "sphsim.engine.smoothing.fixed"


def scheme_module(effect_names):
    """The smoothing scheme of a scene's effects: the one a smoothing effect names, else fixed h."""
    names = [name for name in effect_names if name in physics.SMOOTHING_EFFECTS]
    if len(names) > 1:
        raise ValueError(f"effects: at most one smoothing-length scheme, got {names}")
    if not names:
        return importlib.import_module(FIXED)
    return importlib.import_module(physics.effect_module(names[0]).SCHEME)


class Reorder:
    """Re-orders states for the neighbour search into arrays it owns.

    Fresh arrays for every evaluation cost more than the gathers themselves at large N (measured
    at N = 1e6, 2D: 21000 page faults and 0.24 s of CPU per re-ordering, under load). So the
    state it returned last, once handed back, becomes the buffer of the next result but one: a
    caller that keeps an evaluated state must copy it before passing it back twice. States made
    elsewhere (new_particles, snapshots) are never written."""

    def __init__(self):
        self._last = None
        self._spare = None
        self._scratch = None

    def __call__(self, S, order, overwritten=()):
        from sphsim.engine.particles import CARRIED, Particles

        out = self._spare
        if out is None or out is S or out.x.shape != S.x.shape:   # never gather a state into itself
            out = Particles(*[np.empty_like(arr) for arr in S])
        _gather_carried(S.x, S.v, S.m, S.u, S.h, S.omega, S.ids, order,
                        out.x, out.v, out.m, out.u, out.h, out.omega, out.ids)
        for name, arr in zip(Particles._fields, out):
            if name not in CARRIED and name not in overwritten:
                arr[...] = 0.0
        self._spare = S if S is self._last else None
        self._last = out
        return out

    @property
    def last(self):
        """The state it returned last (whose arrays are its own)."""
        return self._last

    def follow(self, arr, order):
        """arr re-ordered in place (the integrator's half-step arrays)."""
        if self._scratch is None or self._scratch.shape != arr.shape:
            self._scratch = np.empty_like(arr)
        _gather_rows(arr.reshape(-1, arr.shape[-1]), order, self._scratch.reshape(-1, arr.shape[-1]))
        arr[...] = self._scratch


@jit(parallel=True)
def _gather_carried(x, v, m, u, h, omega, ids, order, xo, vo, mo, uo, ho, oo, io):
    """Everything a particle carries (particles.CARRIED) gathered in one parallel pass."""
    for i in prange(order.shape[0]):
        j = order[i]
        for k in range(3):
            xo[k, i] = x[k, j]
            vo[k, i] = v[k, j]
        mo[i] = m[j]
        uo[i] = u[j]
        ho[i] = h[j]
        oo[i] = omega[j]
        io[i] = ids[j]


@jit(parallel=True)
def _gather_rows(a, order, out):
    for i in prange(order.shape[0]):
        j = order[i]
        for k in range(a.shape[0]):
            out[k, i] = a[k, j]
