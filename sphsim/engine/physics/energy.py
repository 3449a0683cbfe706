"""Thermal energy equation du_i/dt = (P_i/rho_i^2) sum_j m_j v_ij . grad_i W_ij (Monaghan 2005).

With it the integrator evolves u, and an ideal-gas EOS (P = (gamma - 1) rho u) reads it, so
compression heats the gas and total energy (kinetic + internal + potential) is conserved.

`energy.form: total` evolves e = v^2/2 + u instead (the lecture's section 03.2), with
de_i/dt = du_i/dt + v_i . dv_i/dt, every effect's force included (add_work). For the pressure
force and this du/dt that sum is, term by term, the lecture's
de_i/dt = -sum_j m_j (P_i v_j/rho_i^2 + P_j v_i/rho_j^2) . grad_i W_ij, which is antisymmetric in
i and j, and so is viscosity's -(1/2) sum_j m_j Pi_ij (v_i + v_j) . grad_i W_ij: sum_i m_i e_i
changes only by the work of the particle forces (toy gravity, damping). u = e - v^2/2 is
recovered for the equation of state; under this form S.dudt holds de/dt.

Under `kernel.gradient: iad`, grad_i W_ij is the corrected G_i of the pressure force
(term_corrected), so the pair still exchanges exactly the work its forces do.
"""
from typing import NamedTuple

import numpy as np

from sphsim.engine.jit import jit_term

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


def add_work(S):
    """S.dudt += v . a: du/dt becomes de/dt with the velocities the terms saw (energy.form: total)."""
    S.dudt[:] += np.einsum("ki,ki->i", S.v, S.a)


@jit_term
def term_corrected(i, j, dx, dy, dz, w, Fi, Fj, gi, gj, h, S, prm):
    """(P_i/rho_i^2) m_j v_ij . G_i, G_i the corrected gradient of W(h_i); adds to du_i/dt."""
    vg = ((S.v[0, i] - S.v[0, j]) * gi[0] + (S.v[1, i] - S.v[1, j]) * gi[1]
          + (S.v[2, i] - S.v[2, j]) * gi[2])
    return 0.0, 0.0, 0.0, prm.scale * S.P_rho2[i] * S.m[j] * vg, 0.0
