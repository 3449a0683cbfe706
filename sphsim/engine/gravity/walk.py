"""The field of every particle: a tree walk shared by each leaf's particles, and the O(N^2) sum.

Each leaf of the kd-tree is a group: one walk from the root decides, node by node, for all the
group's particles at once (Barnes & Hut 1986 with groups, as GADGET-2 and Phantom walk them):

- a node whose box stays beyond every pair's softening (box gap >= S max(h_group, h_node))
  and that passes the opening test b_node + b_group < theta |X_node - X_group| (b: the largest
  distance from a node's centre of mass to its box's corners) is *accepted*: its monopole and
  quadrupole field, with the field's gradient and second derivatives, is summed at the group's
  centre of mass, and each particle takes the Taylor series from there (Phantom's scheme, Price
  et al. 2018): one evaluation per node and group instead of one per node and particle;
- a leaf that is not accepted is tested again for each particle of the group (its own distance
  to the leaf's box and centre of mass): accepted there, it acts as its multipoles on that
  particle, else particle by particle, kernel-softened within the supports (softening.py);
- any other node is opened (its children pushed, the first on top).

The criterion is geometric with b_max (Salmon & Warren 1994: a node whose centre of mass sits
near a corner is opened sooner than a box-size rule would), and symmetric in node and group
(Dehnen 2002), so it bounds the Taylor series' error as well as the multipoles'. Each group writes only its own particles, in the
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
               quadrupole, stack_size, acc, phi, dphi):
    """acc (3, N), phi (N,), dphi (N,) of particles in tree order, per unit G; accepted nodes act
    as monopole and quadrupole, or (quadrupole False) as their monopole alone."""
    for g in prange(leaves.shape[0]):
        _group(leaves[g], child, start, end, mass, com, quad, lo, hi, hmax, bmax, x, m, h, soft, theta,
               quadrupole, stack_size, acc, phi, dphi)


@jit
def _group(leaf, child, start, end, mass, com, quad, lo, hi, hmax, bmax, x, m, h, soft, theta,
           quadrupole, stack_size, acc, phi, dphi):
    s, e = start[leaf], end[leaf]
    for p in range(s, e):
        acc[0, p] = acc[1, p] = acc[2, p] = 0.0
        phi[p] = dphi[p] = 0.0
    # the far field about the group's centre of mass c: its value, gradient and second
    # derivatives there (Taylor, as Phantom's leaves), summed over the accepted nodes
    field = np.zeros(3)
    grad = np.zeros((3, 3))
    curv = np.zeros((3, 3, 3))
    pot = np.zeros(1)
    stack = np.empty(stack_size, dtype=np.int64)
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        k = stack[top]
        reach = soft.support * max(hmax[leaf], hmax[k])
        if _gap2(lo, hi, leaf, k) >= reach * reach and _opens_not(com, bmax, k, leaf, theta):
            _expand(k, leaf, mass, com, quad, quadrupole, field, grad, curv, pot)
        elif child[k] < 0:
            for p in range(s, e):   # the group's test failed: each particle's own, else pair by pair
                if _accepts(p, k, com, lo, hi, hmax, bmax, x, h, soft.support, theta):
                    _multipole(p, k, mass, com, quad, quadrupole, x, acc, phi)
                else:
                    _direct(p, start[k], end[k], x, m, h, soft, acc, phi, dphi)
        else:
            stack[top] = child[k] + 1
            stack[top + 1] = child[k]
            top += 2
    for p in range(s, e):
        _taylor(p, leaf, com, x, field, grad, curv, pot[0], acc, phi)


@jit
def _opens_not(com, bmax, k, g, theta):
    """Node k may act on group g through the expansion: b_k + b_g < theta |X_k - X_g| (the
    symmetric criterion of Dehnen 2002, which bounds both the multipoles' and the Taylor
    series' truncation)."""
    d2 = 0.0
    for a in range(3):
        d = com[k, a] - com[g, a]
        d2 += d * d
    b = bmax[k] + bmax[g]
    return b * b < theta * theta * d2


@jit
def _expand(k, g, mass, com, quad, quadrupole, field, grad, curv, pot):
    """Adds node k's field at the group's centre c: the acceleration (monopole and quadrupole),
    its gradient and second derivatives (monopole), and the potential."""
    r = np.empty(3)
    for a in range(3):
        r[a] = com[g, a] - com[k, a]
    r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    inv = 1.0 / np.sqrt(r2)
    inv2 = inv * inv
    inv3 = inv * inv2
    inv5 = inv3 * inv2
    inv7 = inv5 * inv2
    M = mass[k]
    pot[0] -= M * inv
    for i in range(3):
        field[i] -= M * inv3 * r[i]
        for j in range(3):
            grad[i, j] += 3.0 * M * inv5 * r[i] * r[j] - (M * inv3 if i == j else 0.0)
            for l in range(3):
                t = 0.0
                if i == j:
                    t += r[l]
                if i == l:
                    t += r[j]
                if j == l:
                    t += r[i]
                curv[i, j, l] += 3.0 * M * (t * inv5 - 5.0 * r[i] * r[j] * r[l] * inv7)
    if quadrupole:
        q = quad[k]
        qx = q[0] * r[0] + q[3] * r[1] + q[4] * r[2]
        qy = q[3] * r[0] + q[1] * r[1] + q[5] * r[2]
        qz = q[4] * r[0] + q[5] * r[1] + q[2] * r[2]
        rqr = r[0] * qx + r[1] * qy + r[2] * qz
        radial = -2.5 * rqr * inv7
        field[0] += radial * r[0] + qx * inv5
        field[1] += radial * r[1] + qy * inv5
        field[2] += radial * r[2] + qz * inv5
        pot[0] -= 0.5 * rqr * inv5


@jit
def _taylor(p, g, com, x, field, grad, curv, pot, acc, phi):
    """The expansion at particle p: a = F + D d + (1/2) D2 d d, phi = phi_c - F.d - (1/2) d.D.d,
    d = x_p - c."""
    d = np.empty(3)
    for a in range(3):
        d[a] = x[a, p] - com[g, a]
    for i in range(3):
        a_i = field[i]
        for j in range(3):
            a_i += grad[i, j] * d[j]
            for l in range(3):
                a_i += 0.5 * curv[i, j, l] * d[j] * d[l]
        acc[i, p] += a_i
    lin = 0.0
    quad_form = 0.0
    for i in range(3):
        lin += field[i] * d[i]
        for j in range(3):
            quad_form += d[i] * grad[i, j] * d[j]
    phi[p] += pot - lin - 0.5 * quad_form


@jit
def _accepts(p, k, com, lo, hi, hmax, bmax, x, h, support, theta):
    """The group test for particle p alone: node k beyond p's and k's supports and within the
    opening angle seen from p."""
    gap2 = 0.0
    d2 = 0.0
    for a in range(3):
        gap = max(lo[k, a] - x[a, p], x[a, p] - hi[k, a], 0.0)
        gap2 += gap * gap
        d = x[a, p] - com[k, a]
        d2 += d * d
    reach = support * max(h[p], hmax[k])
    return gap2 >= reach * reach and bmax[k] * bmax[k] < theta * theta * d2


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
def _multipole(p, k, mass, com, quad, quadrupole, x, acc, phi):
    """Node k's monopole and quadrupole at particle p (per unit G): phi = -M/r - (r.Q.r)/(2 r^5),
    a = -M r/r^3 + Q r/r^5 - (5/2)(r.Q.r) r/r^7, r = x_p - X_k."""
    rx, ry, rz = x[0, p] - com[k, 0], x[1, p] - com[k, 1], x[2, p] - com[k, 2]
    r2 = rx * rx + ry * ry + rz * rz
    inv = 1.0 / np.sqrt(r2)
    inv2 = inv * inv
    inv3 = inv * inv2
    if not quadrupole:
        acc[0, p] -= mass[k] * inv3 * rx
        acc[1, p] -= mass[k] * inv3 * ry
        acc[2, p] -= mass[k] * inv3 * rz
        phi[p] -= mass[k] * inv
        return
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
    """Particles s..e-1 on particle p, kernel-softened within the supports (p itself left out)."""
    ax = ay = az = pot = dh = 0.0
    hp = h[p]
    for j in range(s, e):
        if j == p:
            continue
        dx, dy, dz = x[0, p] - x[0, j], x[1, p] - x[1, j], x[2, p] - x[2, j]
        r2 = dx * dx + dy * dy + dz * dz
        r = np.sqrt(r2)
        reach = soft.support * max(hp, h[j])
        if r2 >= reach * reach:   # beyond both supports: Newton's, without the tables
            f = -m[j] / (r2 * r)
            pot -= m[j] / r
        else:
            f = -m[j] * 0.5 * (one_force(soft, r, r2, hp) + one_force(soft, r, r2, h[j]))
            pot += m[j] * 0.5 * (one_potential(soft, r, hp) + one_potential(soft, r, h[j]))
            q = r / hp
            if q < soft.support:
                dh += m[j] * lookup(soft.dh, soft.step, q) / (hp * hp)
        ax += f * dx
        ay += f * dy
        az += f * dz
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
