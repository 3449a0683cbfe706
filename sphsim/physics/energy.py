"""Thermal energy equation du_i/dt = (P_i/rho_i^2) sum_j m_j v_ij . grad_i W_ij (Monaghan 2005).

With it the integrator evolves u, and an ideal-gas EOS (P = (gamma - 1) rho u) reads it, so
compression heats the gas and total energy (kinetic + internal + potential) is conserved.
"""
from typing import NamedTuple

from sphsim._jit import jit_term

STAGE = "pair"
NEEDS_EOS = True
EVOLVES_U = True


class EnergyParams(NamedTuple):
    scale: float   # 1.0; a field so the tuple has a numba type


def params(scene, derived):
    return EnergyParams(scale=1.0)


@jit_term
def term(i, j, dx, dy, dz, w, Fi, Fj, h, S, prm):
    """(P_i/rho_i^2) m_j v_ij . grad_i W_ij(h_i); adds to du_i/dt (variable h: P_rho2 has 1/Omega_i)."""
    vr = ((S.v[0, i] - S.v[0, j]) * dx + (S.v[1, i] - S.v[1, j]) * dy
          + (S.v[2, i] - S.v[2, j]) * dz)
    return 0.0, 0.0, 0.0, prm.scale * S.P_rho2[i] * S.m[j] * vr * Fi, 0.0
