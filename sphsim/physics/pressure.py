"""Symmetric pressure force (Gingold & Monaghan 1982, MNRAS 199, 115).

dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij: pairwise antisymmetric, so
total momentum is conserved to round-off.
"""
from typing import NamedTuple

from sphsim._jit import jit_term

STAGE = "pair"
NEEDS_EOS = True


class PressureParams(NamedTuple):
    scale: float   # 1.0; a field so the tuple has a numba type


def params(scene, derived):
    return PressureParams(scale=1.0)


@jit_term
def term(i, j, dx, dy, dz, w, F, h, S, prm):
    """-m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij; adds to dv_i/dt (P/rho^2 from the EOS pass)."""
    s = -prm.scale * S.m[j] * (S.P_rho2[i] + S.P_rho2[j]) * F
    return s * dx, s * dy, s * dz, 0.0, 0.0
