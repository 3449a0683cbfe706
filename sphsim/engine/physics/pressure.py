"""Symmetric pressure force (Gingold & Monaghan 1982, MNRAS 199, 115).

dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij: pairwise antisymmetric, so
total momentum is conserved to round-off. With variable h (Price 2012, eq. 37) each side takes
its own kernel gradient and grad-h factor: P_i/(Omega_i rho_i^2) grad W(h_i) + P_j/(Omega_j rho_j^2)
grad W(h_j), still antisymmetric.

Under `kernel.gradient: iad` the two gradients are the corrected ones, G_i = C_i (x_j - x_i) W(h_i)
and G_j = C_j (x_j - x_i) W(h_j) (term_corrected; Rosswog 2015, MNRAS 448, 3628, the IAD0 form):
the pair's forces are still equal and opposite, so momentum stays conserved to round-off.
"""
from typing import NamedTuple

from sphsim.engine.jit import jit_term

STAGE = "pair"
NEEDS_EOS = True


class PressureParams(NamedTuple):
    scale: float   # 1.0; a field so the tuple has a numba type


def params(scene, derived):
    return PressureParams(scale=1.0)


@jit_term
def term(i, j, dx, dy, dz, w, Fi, Fj, h, S, prm):
    """-m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij; adds to dv_i/dt (P/rho^2 from the EOS pass)."""
    s = -prm.scale * S.m[j] * (S.P_rho2[i] * Fi + S.P_rho2[j] * Fj)
    return s * dx, s * dy, s * dz, 0.0, 0.0


@jit_term
def term_corrected(i, j, dx, dy, dz, w, Fi, Fj, gi, gj, h, S, prm):
    """-m_j (P_i/rho_i^2 G_i + P_j/rho_j^2 G_j), gi and gj the corrected gradients at i."""
    si = -prm.scale * S.m[j] * S.P_rho2[i]
    sj = -prm.scale * S.m[j] * S.P_rho2[j]
    return si * gi[0] + sj * gj[0], si * gi[1] + sj * gj[1], si * gi[2] + sj * gj[2], 0.0, 0.0
