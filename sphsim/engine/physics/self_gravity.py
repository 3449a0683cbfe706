"""Self-gravity: each particle pulled by every other, Newtonian beyond the kernel's support and
kernel-softened within it (softening = the particle's own h; Price & Monaghan 2007).

The field is not a neighbour term: it comes from the gravity seam (sphsim.engine.gravity: a
tree walk or the O(N^2) sum), which the force evaluation runs before the accelerations pass
(FIELD) and hands in through fill(); the term only adds it. Potential energy 1/2 sum m_i phi_i
(phi_i per unit mass, pairs counted once) goes into the diagnostics, so their total energy is
kinetic + thermal + potential.

Time step: the force criterion (time.force_factor sqrt(h / abs(a))) already sees gravity's
acceleration; max_dt adds the free-fall limit time.force_factor / sqrt(G rho_max) as a guard for a dense region
whose acceleration is still small. In a smooth star it does not bind: the force criterion's step,
sqrt(h / (G M / R^2)), is sqrt(h / R) of the free-fall time sqrt(R^3 / (G M)).
"""
import math
from typing import NamedTuple

import numpy as np

from sphsim.engine.jit import jit_term

STAGE = "particle"
NEEDS_EOS = False
FIELD = True   # prm.acc and prm.phi are filled by the gravity seam before each force pass


class SelfGravityParams(NamedTuple):
    G: float
    acc: np.ndarray    # (3, N) in the state's order
    phi: np.ndarray    # (N,)
    rho_max: float


def params(scene, derived):
    return SelfGravityParams(G=scene.gravity.G, acc=np.zeros((3, 0)), phi=np.zeros(0), rho_max=0.0)


def fill(prm, field, S):
    """prm with the field just computed for state S (sphsim.engine.gravity.FieldResult)."""
    rho_max = float(S.rho.max()) if S.rho.size else 0.0
    return prm._replace(acc=field.acc, phi=field.phi, rho_max=rho_max)


@jit_term
def term(i, S, prm):
    """The field at particle i; adds to dv_i/dt."""
    return prm.acc[0, i], prm.acc[1, i], prm.acc[2, i], 0.0, 0.0


def potential_energy(S, prm):
    """1/2 sum_i m_i phi_i of the last evaluation."""
    return 0.5 * float(np.dot(S.m, prm.phi)) if prm.phi.size == S.m.size else 0.0


MAX_DT_RULE = "time.force_factor / sqrt(G rho_max)"


def max_dt(prm, factor):
    """factor / sqrt(G rho_max): a fraction of the free-fall time of the densest particle."""
    return factor / math.sqrt(prm.G * prm.rho_max) if prm.G * prm.rho_max > 0 else math.inf
