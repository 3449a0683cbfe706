"""Node moments for the gravity walk: mass, centre of mass, traceless quadrupole, the current
bounding box, the largest h and the opening radius b_max, on the kd-tree's nodes.

The tree's topology (start, end, child; sphsim.engine.neighbours.tree) is all that is reused:
boxes and moments come from the positions now, so a tree built a few steps ago (the one adaptive
h keeps) still serves, only less tightly. Children follow their parents, so one backward pass
builds every node from its children (leaves from their particles).

The quadrupole about the centre of mass X, Q_ab = sum m (3 d_a d_b - d.d delta_ab), d = x - X,
stored as (xx, yy, zz, xy, xz, yz); a parent's is its children's moved to its own centre by the
parallel-axis rule Q_c + M_c (3 s_a s_b - s.s delta_ab), s = X_c - X.
"""
from typing import NamedTuple

import numpy as np

from sphsim.engine.jit import jit


class Moments(NamedTuple):
    mass: np.ndarray   # (n_nodes,)
    com: np.ndarray    # (n_nodes, 3)
    quad: np.ndarray   # (n_nodes, 6)
    lo: np.ndarray     # (n_nodes, 3) bounding box of the positions now
    hi: np.ndarray     # (n_nodes, 3)
    hmax: np.ndarray   # (n_nodes,) largest smoothing length inside
    bmax: np.ndarray   # (n_nodes,) largest distance from the centre of mass to the box's corners


def node_moments(child, start, end, x, m, h):
    """Moments of every node over x (3, N), m, h in tree order."""
    n_nodes = child.shape[0]
    out = Moments(mass=np.empty(n_nodes), com=np.empty((n_nodes, 3)), quad=np.empty((n_nodes, 6)),
                  lo=np.empty((n_nodes, 3)), hi=np.empty((n_nodes, 3)), hmax=np.empty(n_nodes),
                  bmax=np.empty(n_nodes))
    _moments(child, start, end, x, m, h, *out)
    return out


@jit
def _moments(child, start, end, x, m, h, mass, com, quad, lo, hi, hmax, bmax):
    for k in range(child.shape[0] - 1, -1, -1):
        c = child[k]
        if c < 0:
            _leaf(k, start[k], end[k], x, m, h, mass, com, quad, lo, hi, hmax)
        else:
            _parent(k, c, mass, com, quad, lo, hi, hmax)
        b2 = 0.0
        for a in range(3):
            far = max(com[k, a] - lo[k, a], hi[k, a] - com[k, a])
            b2 += far * far
        bmax[k] = np.sqrt(b2)


@jit
def _leaf(k, s, e, x, m, h, mass, com, quad, lo, hi, hmax):
    total, top = 0.0, 0.0
    c = np.zeros(3)
    for a in range(3):
        lo[k, a], hi[k, a] = np.inf, -np.inf
    for p in range(s, e):
        total += m[p]
        top = max(top, h[p])
        for a in range(3):
            c[a] += m[p] * x[a, p]
            lo[k, a] = min(lo[k, a], x[a, p])
            hi[k, a] = max(hi[k, a], x[a, p])
    for a in range(3):
        com[k, a] = c[a] / total if total > 0.0 else 0.5 * (lo[k, a] + hi[k, a])
    q = np.zeros(6)
    for p in range(s, e):
        _add_quad(q, m[p], x[0, p] - com[k, 0], x[1, p] - com[k, 1], x[2, p] - com[k, 2])
    quad[k] = q
    mass[k], hmax[k] = total, top


@jit
def _parent(k, c, mass, com, quad, lo, hi, hmax):
    total = mass[c] + mass[c + 1]
    for a in range(3):
        if total > 0.0:
            com[k, a] = (mass[c] * com[c, a] + mass[c + 1] * com[c + 1, a]) / total
        else:
            com[k, a] = 0.5 * (com[c, a] + com[c + 1, a])
        lo[k, a] = min(lo[c, a], lo[c + 1, a])
        hi[k, a] = max(hi[c, a], hi[c + 1, a])
    q = np.zeros(6)
    for d in (c, c + 1):
        for t in range(6):
            q[t] += quad[d, t]
        _add_quad(q, mass[d], com[d, 0] - com[k, 0], com[d, 1] - com[k, 1], com[d, 2] - com[k, 2])
    quad[k] = q
    mass[k], hmax[k] = total, max(hmax[c], hmax[c + 1])


@jit
def _add_quad(q, m, dx, dy, dz):
    """q += m (3 d d^T - (d.d) I), as (xx, yy, zz, xy, xz, yz)."""
    d2 = dx * dx + dy * dy + dz * dz
    q[0] += m * (3.0 * dx * dx - d2)
    q[1] += m * (3.0 * dy * dy - d2)
    q[2] += m * (3.0 * dz * dz - d2)
    q[3] += m * 3.0 * dx * dy
    q[4] += m * 3.0 * dx * dz
    q[5] += m * 3.0 * dy * dz
