"""The softening correction of variable h (Price & Monaghan 2007, MNRAS 374, 1347, eqs. 26-27).

When h_i follows the density, the softened potential energy changes with h as well as with the
positions, and the equations of motion from the Lagrangian gain

  a_i += -(1/2) sum_j m_j [ (zeta_i / Omega_i) grad_i W_ij(h_i) + (zeta_j / Omega_j) grad_i W_ij(h_j) ]

with zeta_i = (dh_i/drho_i) sum_j m_j d phi_ij(h_i)/dh_i, dh/drho = -h / (3 rho) for
h = eta (m/rho)^(1/3). Without it the softened field does work that the energy does not
account for (measured on the Evrard collapse: the docs' self-gravity page). The pairs are those
within the kernel's support: the tree's leaves near each group, walked as the field's are.
"""
import numpy as np
from numba import prange

from sphsim.engine.gravity.softening import kernel_gradient
from sphsim.engine.gravity.walk import box_gap2
from sphsim.engine.jit import jit, jit_inline


def zeta_over_omega(h, rho, omega, dphi):
    """zeta_i / Omega_i from the walk's sum_j m_j d phi_ij/dh_i (G included)."""
    return -(h / (3.0 * rho)) * dphi / omega


@jit(parallel=True)
def correction(child, start, end, leaves, lo, hi, hmax, x, m, h, z, soft, stack_size, acc):
    """Adds the correction to acc (3, N), all in tree order."""
    for g in prange(leaves.shape[0]):
        _group(leaves[g], child, start, end, lo, hi, hmax, x, m, h, z, soft, stack_size, acc)


@jit
def _group(leaf, child, start, end, lo, hi, hmax, x, m, h, z, soft, stack_size, acc):
    support = soft.support
    stack = np.empty(stack_size, dtype=np.int64)
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        k = stack[top]
        reach = support * max(hmax[leaf], hmax[k])
        if box_gap2(lo, hi, leaf, k) >= reach * reach:
            continue
        if child[k] >= 0:
            stack[top] = child[k] + 1
            stack[top + 1] = child[k]
            top += 2
            continue
        for p in range(start[leaf], end[leaf]):
            _pairs(p, start[k], end[k], x, m, h, z, soft, acc)


@jit_inline
def _pairs(p, s, e, x, m, h, z, soft, acc):
    ax = ay = az = 0.0
    hp = h[p]
    inv_hp = 1.0 / hp
    support = soft.support
    for j in range(s, e):
        if j == p:
            continue
        dx, dy, dz = x[0, p] - x[0, j], x[1, p] - x[1, j], x[2, p] - x[2, j]
        r2 = dx * dx + dy * dy + dz * dz
        reach = support * max(hp, h[j])
        if r2 >= reach * reach:
            continue
        r = np.sqrt(r2)
        gi = 0.0
        if r < support * hp:
            gi = z[p] * kernel_gradient(soft, r * inv_hp) * inv_hp ** 5
        gj = 0.0
        if r < support * h[j]:
            inv_hj = 1.0 / h[j]
            gj = z[j] * kernel_gradient(soft, r * inv_hj) * inv_hj ** 5
        f = -0.5 * m[j] * (gi + gj)
        ax += f * dx
        ay += f * dy
        az += f * dz
    acc[0, p] += ax
    acc[1, p] += ay
    acc[2, p] += az
