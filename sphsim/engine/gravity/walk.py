"""The field of every particle: a tree walk shared by each leaf's particles, and the O(N^2) sum.

Each leaf of the kd-tree is a group: one walk from the root decides, node by node, for all the
group's particles at once (Barnes & Hut 1986 with groups, as GADGET-2 and Phantom walk them):

- a node whose box stays beyond every pair's softening (box gap >= S max(h_group, h_node))
  and whose opening radius b_max is below theta times the distance from its centre of mass to
  the group's box is *accepted*: its monopole and quadrupole act on each particle of the group;
- a leaf that is not accepted acts particle by particle, kernel-softened (softening.py);
- any other node is opened (its children pushed, the first on top).

The criterion is geometric with b_max (Salmon & Warren 1994: a node whose centre of mass sits
near a corner is opened sooner than a box-size rule would) and measured from the group's box,
so it holds for every particle of the group. Each group writes only its own particles, in the
order its walk visits nodes: the sums are the same for any number of threads.

Per particle the walk gives the acceleration, the potential (per unit mass, negative) and
sum_j m_j d phi_ij(h_i) / dh_i over its softened neighbours (the zeta of variable h's softening
correction, sphsim.engine.gravity.correction).
"""
import numpy as np
from numba import prange

from sphsim.engine.gravity.softening import lookup, one_force, one_potential
from sphsim.engine.jit import jit


@jit(parallel=True)
def tree_field(child, start, end, leaves, mass, com, quad, lo, hi, hmax, bmax, x, m, h, soft, theta,
               stack_size, acc, phi, dphi):
    """acc (3, N), phi (N,), dphi (N,) of particles in tree order, per unit G."""
    for g in prange(leaves.shape[0]):
        _group(leaves[g], child, start, end, mass, com, quad, lo, hi, hmax, bmax, x, m, h, soft, theta,
               stack_size, acc, phi, dphi)


@jit
def _group(leaf, child, start, end, mass, com, quad, lo, hi, hmax, bmax, x, m, h, soft, theta,
           stack_size, acc, phi, dphi):
    s, e = start[leaf], end[leaf]
    for p in range(s, e):
        acc[0, p] = acc[1, p] = acc[2, p] = 0.0
        phi[p] = dphi[p] = 0.0
    stack = np.empty(stack_size, dtype=np.int64)
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        k = stack[top]
        reach = soft.support * max(hmax[leaf], hmax[k])
        if _gap2(lo, hi, leaf, k) >= reach * reach and bmax[k] * bmax[k] < theta * theta * _dist2(com, lo, hi, k, leaf):
            for p in range(s, e):
                _multipole(p, k, mass, com, quad, x, acc, phi)
        elif child[k] < 0:
            for p in range(s, e):
                _direct(p, start[k], end[k], x, m, h, soft, acc, phi, dphi)
        else:
            stack[top] = child[k] + 1
            stack[top + 1] = child[k]
            top += 2


@jit
def _gap2(lo, hi, g, k):
    """Squared distance between the boxes of nodes g and k (0 where they overlap)."""
    d2 = 0.0
    for a in range(3):
        gap = max(lo[k, a] - hi[g, a], lo[g, a] - hi[k, a], 0.0)
        d2 += gap * gap
    return d2


@jit
def _dist2(com, lo, hi, k, g):
    """Squared distance from node k's centre of mass to the nearest point of node g's box."""
    d2 = 0.0
    for a in range(3):
        gap = max(lo[g, a] - com[k, a], com[k, a] - hi[g, a], 0.0)
        d2 += gap * gap
    return d2


@jit
def _multipole(p, k, mass, com, quad, x, acc, phi):
    """Node k's monopole and quadrupole at particle p (per unit G): phi = -M/r - (r.Q.r)/(2 r^5),
    a = -M r/r^3 + Q r/r^5 - (5/2)(r.Q.r) r/r^7, r = x_p - X_k."""
    rx, ry, rz = x[0, p] - com[k, 0], x[1, p] - com[k, 1], x[2, p] - com[k, 2]
    r2 = rx * rx + ry * ry + rz * rz
    inv = 1.0 / np.sqrt(r2)
    inv2 = inv * inv
    inv3 = inv * inv2
    inv5 = inv3 * inv2
    q = quad[k]
    qx = q[0] * rx + q[3] * ry + q[4] * rz
    qy = q[3] * rx + q[1] * ry + q[5] * rz
    qz = q[4] * rx + q[5] * ry + q[2] * rz
    rqr = rx * qx + ry * qy + rz * qz
    radial = -mass[k] * inv3 - 2.5 * rqr * inv5 * inv2
    acc[0, p] += radial * rx + qx * inv5
    acc[1, p] += radial * ry + qy * inv5
    acc[2, p] += radial * rz + qz * inv5
    phi[p] += -mass[k] * inv - 0.5 * rqr * inv5


@jit
def _direct(p, s, e, x, m, h, soft, acc, phi, dphi):
    """Particles s..e-1 on particle p, kernel-softened (p itself left out)."""
    ax = ay = az = pot = dh = 0.0
    hp = h[p]
    for j in range(s, e):
        if j == p:
            continue
        dx, dy, dz = x[0, p] - x[0, j], x[1, p] - x[1, j], x[2, p] - x[2, j]
        r2 = dx * dx + dy * dy + dz * dz
        r = np.sqrt(r2)
        f = -m[j] * 0.5 * (one_force(soft, r, r2, hp) + one_force(soft, r, r2, h[j]))
        ax += f * dx
        ay += f * dy
        az += f * dz
        pot += m[j] * 0.5 * (one_potential(soft, r, hp) + one_potential(soft, r, h[j]))
        q = r / hp
        if q < soft.support:
            dh += m[j] * lookup(soft.dh, soft.step, q) / (hp * hp)
    acc[0, p] += ax
    acc[1, p] += ay
    acc[2, p] += az
    phi[p] += pot
    dphi[p] += dh


@jit(parallel=True)
def direct_field(x, m, h, soft, acc, phi, dphi):
    """The O(N^2) sum over every pair, softened as the walk's leaves are (per unit G)."""
    n = m.shape[0]
    for i in prange(n):
        acc[0, i] = acc[1, i] = acc[2, i] = 0.0
        phi[i] = dphi[i] = 0.0
        _direct(i, 0, n, x, m, h, soft, acc, phi, dphi)
