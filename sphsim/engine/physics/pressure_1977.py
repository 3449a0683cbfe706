"""The first SPH equation of motion (Gingold & Monaghan 1977; Lucy 1977).

dv_i/dt = -(1/rho_i) sum_j (m_j/rho_j) P_j grad_i W_ij: the direct SPH gradient of P divided by
rho_i. The pair force m_i m_j P_j/(rho_i rho_j) grad_i W_ij is not antisymmetric in i and j (its
partner carries P_i), so, as the lecture notes, neither linear nor angular momentum is conserved;
`pressure` (Gingold & Monaghan 1982) is the form that is. With variable h it takes grad W(h_i)
and no grad-h factor (the 1977 paper has none).
"""
from typing import NamedTuple

from sphsim.engine.jit import jit_term

STAGE = "pair"
NEEDS_EOS = True


class Pressure1977Params(NamedTuple):
    scale: float   # 1.0; a field so the tuple has a numba type


def params(scene, derived):
    return Pressure1977Params(scale=1.0)


@jit_term
def term(i, j, dx, dy, dz, w, Fi, Fj, h, S, prm):
    """-(m_j/(rho_i rho_j)) P_j grad_i W_ij; adds to dv_i/dt (P from the EOS pass)."""
    s = -prm.scale * S.m[j] * S.P[j] / (S.rho[i] * S.rho[j]) * Fi
    return s * dx, s * dy, s * dz, 0.0, 0.0
