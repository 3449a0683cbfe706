"""Variable h's softening correction to self-gravity (Price & Monaghan 2007, MNRAS 374, 1347).

When h follows the density, the softened potential energy changes with h as well as with the
positions, and the equations of motion from the Lagrangian gain

  a_i += -(1/2) sum_j m_j [ (zeta_i / Omega_i) grad_i W_ij(h_i) + (zeta_j / Omega_j) grad_i W_ij(h_j) ]

with zeta_i = (dh_i/drho_i) sum_j m_j d phi_ij(h_i)/dh_i and dh/drho = -h / (3 rho). The sums
of d phi/dh come from the gravity walk (FieldResult.dphi); the pair sum is this term in the
force loop, which already holds both kernel gradients of every pair within the supports, so the
correction costs a few operations a pair instead of a walk of its own.

Not named by a scene: the scheme adds it wherever `self_gravity` and `variable_h` are both
named (sphsim.engine.physics.DERIVED_EFFECTS). Without it the softened field does work that the
energy does not account for (the Evrard collapse at N = 2000 to t = 3: 2.7% against 0.12%).
"""
from typing import NamedTuple

import numpy as np

from sphsim.engine.jit import jit_term

STAGE = "pair"
NEEDS_EOS = False
FIELD = True   # prm.z is filled from the gravity seam's field before each force pass


class SelfGravitySofteningParams(NamedTuple):
    z: np.ndarray   # (N,) zeta_i / Omega_i, in the state's order


def params(scene, derived):
    return SelfGravitySofteningParams(z=np.zeros(0))


def fill(prm, field, S):
    """zeta_i / Omega_i from the walk's G sum_j m_j d phi_ij/dh_i."""
    return prm._replace(z=-(S.h / (3.0 * S.rho)) * field.dphi / S.omega)


@jit_term
def term(i, j, dx, dy, dz, w, Fi, Fj, h, S, prm):
    """-(1/2) m_j (z_i grad W(h_i) + z_j grad W(h_j)); adds to dv_i/dt."""
    s = -0.5 * S.m[j] * (prm.z[i] * Fi + prm.z[j] * Fj)
    return s * dx, s * dy, s * dz, 0.0, 0.0
