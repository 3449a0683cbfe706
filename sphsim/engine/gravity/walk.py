"""The field of every particle: a tree walk shared by each leaf's particles, and the O(N^2) sum.

Each leaf of the kd-tree is a group: one walk from the root decides, node by node, for all the
group's particles at once (Barnes & Hut 1986 with groups, as GADGET-2 and Phantom walk them):

- a node whose box stays beyond every pair's softening (box gap >= S max(h_group, h_node))
  and that passes the opening test b_node + b_group < theta dist(X_node, X_group) (b: the largest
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
(Dehnen 2002), so it bounds the Taylor series' error as well as the multipoles'; a particle's
own test is the same with b_group = 0. Each group writes only its own particles, in the order
its walk visits nodes: the sums are the same for any number of threads.

Per particle the walk gives the acceleration, the potential (per unit mass, negative) and
sum_j m_j d phi_ij(h_i) / dh_i over its softened neighbours (the zeta of variable h's softening
correction, sphsim.engine.physics.self_gravity_softening).
"""
import numpy as np
from numba import prange

from sphsim.engine.gravity.softening import softened
from sphsim.engine.jit import jit, jit_inline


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
    grad = np.zeros(6)
    curv = np.zeros(10)
    pot = np.zeros(1)
    stack = np.empty(stack_size, dtype=np.int64)
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        k = stack[top]
        reach = soft.support * max(hmax[leaf], hmax[k])
        if box_gap2(lo, hi, leaf, k) >= reach * reach and _opens_not(com, bmax, k, leaf, theta):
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


@jit_inline
def _opens_not(com, bmax, k, g, theta):
    """Node k may act on group g through the expansion: b_k + b_g < theta dist(X_k, X_g) (the
    symmetric criterion of Dehnen 2002, which bounds both the multipoles' and the Taylor
    series' truncation)."""
    d2 = 0.0
    for a in range(3):
        d = com[k, a] - com[g, a]
        d2 += d * d
    b = bmax[k] + bmax[g]
    return b * b < theta * theta * d2


@jit_inline
def _expand(k, g, mass, com, quad, quadrupole, field, grad, curv, pot):
    """Adds node k's field at the group's centre c: the acceleration (monopole and quadrupole),
    its gradient D_ij = M (3 r_i r_j / r^5 - delta_ij / r^3) and second derivatives
    C_ijl = 3M (delta_ij r_l + delta_il r_j + delta_jl r_i) / r^5 - 15 M r_i r_j r_l / r^7
    (monopole; symmetric, so 6 and 10 numbers), and the potential. r = c - X_k."""
    x, y, z = com[g, 0] - com[k, 0], com[g, 1] - com[k, 1], com[g, 2] - com[k, 2]
    r2 = x * x + y * y + z * z
    inv = 1.0 / np.sqrt(r2)
    inv2 = inv * inv
    inv3 = inv * inv2
    inv5 = inv3 * inv2
    M = mass[k]
    m3 = M * inv3
    a = 3.0 * M * inv5
    b = 5.0 * a * inv2
    pot[0] -= M * inv
    field[0] -= m3 * x
    field[1] -= m3 * y
    field[2] -= m3 * z
    grad[0] += a * x * x - m3   # xx, yy, zz, xy, xz, yz
    grad[1] += a * y * y - m3
    grad[2] += a * z * z - m3
    grad[3] += a * x * y
    grad[4] += a * x * z
    grad[5] += a * y * z
    bx, by, bz = b * x, b * y, b * z
    curv[0] += (3.0 * a - bx * x) * x   # xxx, yyy, zzz, xxy, xxz, xyy, yyz, xzz, yzz, xyz
    curv[1] += (3.0 * a - by * y) * y
    curv[2] += (3.0 * a - bz * z) * z
    curv[3] += (a - bx * x) * y
    curv[4] += (a - bx * x) * z
    curv[5] += (a - by * y) * x
    curv[6] += (a - by * y) * z
    curv[7] += (a - bz * z) * x
    curv[8] += (a - bz * z) * y
    curv[9] -= bx * y * z
    if quadrupole:
        ax, ay, az, qpot = _quadrupole_field(quad[k], x, y, z, inv2, inv5)
        field[0] += ax
        field[1] += ay
        field[2] += az
        pot[0] += qpot


@jit_inline
def _taylor(p, g, com, x, field, grad, curv, pot, acc, phi):
    """The expansion at particle p: a = F + D d + (1/2) C d d, phi = phi_c - F.d - (1/2) d.D.d,
    d = x_p - c."""
    dx, dy, dz = x[0, p] - com[g, 0], x[1, p] - com[g, 1], x[2, p] - com[g, 2]
    gx = grad[0] * dx + grad[3] * dy + grad[4] * dz
    gy = grad[3] * dx + grad[1] * dy + grad[5] * dz
    gz = grad[4] * dx + grad[5] * dy + grad[2] * dz
    c = curv
    cx = c[0] * dx * dx + c[5] * dy * dy + c[7] * dz * dz + 2.0 * (c[3] * dx * dy + c[4] * dx * dz + c[9] * dy * dz)
    cy = c[3] * dx * dx + c[1] * dy * dy + c[8] * dz * dz + 2.0 * (c[5] * dx * dy + c[9] * dx * dz + c[6] * dy * dz)
    cz = c[4] * dx * dx + c[6] * dy * dy + c[2] * dz * dz + 2.0 * (c[9] * dx * dy + c[7] * dx * dz + c[8] * dy * dz)
    acc[0, p] += field[0] + gx + 0.5 * cx
    acc[1, p] += field[1] + gy + 0.5 * cy
    acc[2, p] += field[2] + gz + 0.5 * cz
    phi[p] += pot - (field[0] * dx + field[1] * dy + field[2] * dz) - 0.5 * (gx * dx + gy * dy + gz * dz)


@jit_inline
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


@jit_inline
def box_gap2(lo, hi, g, k):
    """Squared distance between the boxes of nodes g and k (0 where they overlap)."""
    d2 = 0.0
    for a in range(3):
        gap = max(lo[k, a] - hi[g, a], lo[g, a] - hi[k, a], 0.0)
        d2 += gap * gap
    return d2


@jit_inline
def _multipole(p, k, mass, com, quad, quadrupole, x, acc, phi):
    """Node k's monopole and quadrupole at particle p (per unit G): phi = -M/r - (r.Q.r)/(2 r^5),
    a = -M r/r^3 + Q r/r^5 - (5/2)(r.Q.r) r/r^7, r = x_p - X_k."""
    rx, ry, rz = x[0, p] - com[k, 0], x[1, p] - com[k, 1], x[2, p] - com[k, 2]
    r2 = rx * rx + ry * ry + rz * rz
    inv = 1.0 / np.sqrt(r2)
    inv2 = inv * inv
    m3 = mass[k] * inv * inv2
    acc[0, p] -= m3 * rx
    acc[1, p] -= m3 * ry
    acc[2, p] -= m3 * rz
    phi[p] -= mass[k] * inv
    if quadrupole:
        ax, ay, az, pot = _quadrupole_field(quad[k], rx, ry, rz, inv2, inv * inv2 * inv2)
        acc[0, p] += ax
        acc[1, p] += ay
        acc[2, p] += az
        phi[p] += pot


@jit_inline
def _quadrupole_field(q, x, y, z, inv2, inv5):
    """The quadrupole's acceleration and potential at r = (x, y, z) from the node's centre of
    mass (per unit G): Q r/r^5 - (5/2)(r.Q.r) r/r^7 and -(r.Q.r)/(2 r^5)."""
    qx = q[0] * x + q[3] * y + q[4] * z
    qy = q[3] * x + q[1] * y + q[5] * z
    qz = q[4] * x + q[5] * y + q[2] * z
    rqr = x * qx + y * qy + z * qz
    radial = -2.5 * rqr * inv5 * inv2
    return radial * x + qx * inv5, radial * y + qy * inv5, radial * z + qz * inv5, -0.5 * rqr * inv5


@jit_inline
def _direct(p, s, e, x, m, h, soft, acc, phi, dphi):
    """Particles s..e-1 on particle p, kernel-softened within the supports (p itself left out):
    a_p = -sum m_j f_pj (x_p - x_j), f the mean of F(r/h_p)/h_p^3 and F(r/h_j)/h_j^3, each
    1/r^3 beyond its support (Newton's for most pairs, without the tables)."""
    ax = ay = az = pot = dh = 0.0
    hp = h[p]
    inv_hp = 1.0 / hp
    for j in range(s, e):
        if j == p:
            continue
        dx, dy, dz = x[0, p] - x[0, j], x[1, p] - x[1, j], x[2, p] - x[2, j]
        r2 = dx * dx + dy * dy + dz * dz
        inv_r = 1.0 / np.sqrt(r2)
        reach = soft.support * max(hp, h[j])
        if r2 >= reach * reach:
            f = m[j] * inv_r * inv_r * inv_r
            pot -= m[j] * inv_r
        else:
            r = r2 * inv_r
            fp, pp, dp = _softened_or_newton(soft, r * inv_hp, inv_hp, inv_r)
            inv_hj = 1.0 / h[j]
            fj, pj, _ = _softened_or_newton(soft, r * inv_hj, inv_hj, inv_r)
            f = m[j] * 0.5 * (fp + fj)
            pot -= m[j] * 0.5 * (pp + pj)
            dh += m[j] * dp * inv_hp * inv_hp
        ax -= f * dx
        ay -= f * dy
        az -= f * dz
    acc[0, p] += ax
    acc[1, p] += ay
    acc[2, p] += az
    phi[p] += pot
    dphi[p] += dh


@jit_inline
def _softened_or_newton(soft, q, inv_h, inv_r):
    """(F/h^3, P/h, D) of one side of a pair at q = r/h: the tables inside the support, Newton's
    (1/r^3, 1/r, 0) beyond it."""
    if q >= soft.support:
        return inv_r * inv_r * inv_r, inv_r, 0.0
    F, P, D = softened(soft, q)
    return F * inv_h * inv_h * inv_h, P * inv_h, D


@jit(parallel=True)
def direct_field(x, m, h, soft, acc, phi, dphi):
    """The O(N^2) sum over every pair, softened as the walk's leaves are (per unit G)."""
    n = m.shape[0]
    for i in prange(n):
        _direct_row(i, x, m, h, soft, acc, phi, dphi)


@jit
def _direct_row(i, x, m, h, soft, acc, phi, dphi):
    """One particle's sum: a function of its own, so both twins of direct_field call the same
    code (sphsim.engine.jit.Twins: inlined into each, the sums could round differently)."""
    acc[0, i] = acc[1, i] = acc[2, i] = 0.0
    phi[i] = dphi[i] = 0.0
    _direct(i, 0, m.shape[0], x, m, h, soft, acc, phi, dphi)
