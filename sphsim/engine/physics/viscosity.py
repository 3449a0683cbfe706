"""Artificial viscosity (Monaghan 1992, ARA&A 30, 543), for approaching pairs only.

Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij,  mu_ij = h v_ij.x_ij / (r_ij^2 + 0.01 h^2),
with c_ij, rho_ij pair means (and h, grad W pair means under variable h). Adds -m_j Pi_ij grad_i W_ij to dv_i/dt and
(1/2) m_j Pi_ij v_ij.grad_i W_ij to du_i/dt, so the kinetic energy it removes becomes heat.
Under `kernel.gradient: iad` grad_i W_ij is the mean of the corrected gradients (term_corrected).
"""
import math
from typing import NamedTuple

from sphsim.engine.jit import jit_term

STAGE = "pair"
NEEDS_EOS = True
SIGNAL_SPEED = True   # its approach speed can exceed the sound speed: tracked per pair


class ViscosityParams(NamedTuple):
    alpha: float
    beta: float


def params(scene, derived):
    return ViscosityParams(alpha=scene.viscosity.alpha, beta=scene.viscosity.beta)


@jit_term
def term(i, j, dx, dy, dz, w, Fi, Fj, h, S, prm):
    """-m_j Pi_ij grad_i W_ij (and its heating); signal speed c_ij + approach speed."""
    return monaghan(i, j, dx, dy, dz, Fi, Fj, h, S, prm.alpha, prm.beta)


@jit_term
def monaghan(i, j, dx, dy, dz, Fi, Fj, h, S, alpha, beta):
    """The pair's (dv_i/dt, du_i/dt, signal speed) for coefficients alpha, beta (shared with the
    viscosity switch, which gives each pair its own alpha)."""
    vx, vy, vz = S.v[0, i] - S.v[0, j], S.v[1, i] - S.v[1, j], S.v[2, i] - S.v[2, j]
    vr = vx * dx + vy * dy + vz * dz
    if vr >= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    r2 = dx * dx + dy * dy + dz * dz
    mu = h * vr / (r2 + 0.01 * h * h)
    c_ij = 0.5 * (S.cs[i] + S.cs[j])
    pi_ij = (-alpha * c_ij * mu + beta * mu * mu) / (0.5 * (S.rho[i] + S.rho[j]))
    s = -S.m[j] * pi_ij * 0.5 * (Fi + Fj)   # the mean gradient keeps the pair antisymmetric
    vsig = c_ij - vr / math.sqrt(r2)
    return s * dx, s * dy, s * dz, -0.5 * s * vr, vsig


@jit_term
def term_corrected(i, j, dx, dy, dz, w, Fi, Fj, gi, gj, h, S, prm):
    """-m_j Pi_ij (G_i + G_j)/2 (and its heating), with the corrected gradients."""
    return monaghan_corrected(i, j, dx, dy, dz, gi, gj, h, S, prm.alpha, prm.beta)


@jit_term
def monaghan_corrected(i, j, dx, dy, dz, gi, gj, h, S, alpha, beta):
    """monaghan's pair with the mean corrected gradient (G_i + G_j)/2 in place of (Fi + Fj)/2 dx:
    still antisymmetric, so momentum and energy stay conserved. (monaghan itself is left as it
    was, so the standard scenes' numbers do not move by an ulp.)"""
    vx, vy, vz = S.v[0, i] - S.v[0, j], S.v[1, i] - S.v[1, j], S.v[2, i] - S.v[2, j]
    return _corrected_pair(i, j, vx, vy, vz, vx * dx + vy * dy + vz * dz, dx, dy, dz, gi, gj, h, S, alpha, beta)


@jit_term
def monaghan_reconstructed(i, j, dx, dy, dz, gi, gj, ri, rj, h, S, alpha, beta):
    """monaghan_corrected with mu_ij from the velocities reconstructed at the pair's midpoint,
    v_ij - (phi/2) (grad v_i + grad v_j) x_ij (Rosswog 2020, MNRAS 498, 4230; Frontiere et al.
    2017), phi the van Leer limiter 4 A/(1 + A)^2 of A = (x_ij . grad v_i x_ij)/(x_ij . grad v_j x_ij):
    0 where the two slopes disagree (noise, a shock), near 1 in a smooth flow, whose linear
    part then makes no viscosity. ri, rj: grad v_i x_ij and grad v_j x_ij. The heating keeps the
    actual v_ij, so energy stays conserved."""
    vx, vy, vz = S.v[0, i] - S.v[0, j], S.v[1, i] - S.v[1, j], S.v[2, i] - S.v[2, j]
    ri0, ri1, ri2 = ri
    rj0, rj1, rj2 = rj
    ni = ri0 * dx + ri1 * dy + ri2 * dz
    nj = rj0 * dx + rj1 * dy + rj2 * dz
    phi = 4.0 * ni * nj / ((ni + nj) * (ni + nj)) if ni * nj > 0.0 else 0.0
    rx, ry, rz = vx - 0.5 * phi * (ri0 + rj0), vy - 0.5 * phi * (ri1 + rj1), vz - 0.5 * phi * (ri2 + rj2)
    return _corrected_pair(i, j, vx, vy, vz, rx * dx + ry * dy + rz * dz, dx, dy, dz, gi, gj, h, S, alpha, beta)


@jit_term
def _corrected_pair(i, j, vx, vy, vz, vr, dx, dy, dz, gi, gj, h, S, alpha, beta):
    """Pi_ij from the approach speed vr (of the actual or the reconstructed velocities) with the
    mean corrected gradient; the heating from the actual v_ij = (vx, vy, vz)."""
    if vr >= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    r2 = dx * dx + dy * dy + dz * dz
    mu = h * vr / (r2 + 0.01 * h * h)
    c_ij = 0.5 * (S.cs[i] + S.cs[j])
    pi_ij = (-alpha * c_ij * mu + beta * mu * mu) / (0.5 * (S.rho[i] + S.rho[j]))
    s = -S.m[j] * pi_ij * 0.5
    gx, gy, gz = gi[0] + gj[0], gi[1] + gj[1], gi[2] + gj[2]
    vsig = c_ij - vr / math.sqrt(r2)
    return s * gx, s * gy, s * gz, -0.5 * s * (vx * gx + vy * gy + vz * gz), vsig
