"""Self-gravity: the kernel-softened Newtonian field of every particle, by a tree or by the
O(N^2) sum (the `self_gravity` effect, sphsim.engine.physics.self_gravity, reads what it gives).

  softening.py   the field of one particle spread as the kernel: tabulated for any kernel
  moments.py     mass, centre of mass and quadrupole on the kd-tree's nodes
  walk.py        the group walk (Barnes-Hut, geometric b_max criterion) and the direct sum

May import: the kernels, the kd-tree (sphsim.engine.neighbours.tree) and sphsim.engine.jit;
not the physics terms, the smoothing schemes or the loops (import-linter contracts).
"""
from typing import NamedTuple

import numpy as np

from sphsim.engine.gravity.moments import node_moments
from sphsim.engine.gravity.softening import softening_tables
from sphsim.engine.gravity.walk import direct_field, tree_field
from sphsim.engine.neighbours.tree import build_tree

# Particles per leaf (group): a walk per group, shared by its particles. On the polytrope's start,
# theta 0.5, 2 threads, one run each: 16, 32, 64 a leaf took 0.59, 0.57, 0.66 s at N = 1e5 and
# 6.1, 5.5, 5.9 s at 1e6, within this machine's 20-40% noise of one another; 16 kept.
LEAF_SIZE = 16


class FieldResult(NamedTuple):
    acc: np.ndarray    # (3, N) accelerations
    phi: np.ndarray    # (N,) potential per unit mass (negative), self-interaction left out
    dphi: np.ndarray   # (N,) G sum_j m_j d phi_ij(h_i) / dh_i over i's softened neighbours (what
                       # variable h's softening correction reads: physics.self_gravity_softening)


class Field:
    """Callable: (x (3, N), m, h, ids) -> FieldResult, in the order the arrays came in.

    method "tree" walks a kd-tree built over the positions (particles in a leaf ordered by ID,
    so the sums depend on the particles, not on the order they came in: a resumed run gets the
    same bits); "direct" sums every pair in the order given."""

    def __init__(self, kernel_name, G, opening_angle, method="tree", multipole="quadrupole", leaf_size=LEAF_SIZE):
        self.quadrupole = multipole == "quadrupole"
        self.soft = softening_tables(kernel_name)
        self.G, self.theta, self.method, self.leaf_size = float(G), float(opening_angle), method, leaf_size

    def __call__(self, x, m, h, ids):
        # the direct sum sums a one-leaf "tree": particles by ID, whatever order they came in
        tree = build_tree(x, 3, ids, leaf_size=self.leaf_size if self.method == "tree" else m.size + 1)
        order = tree.order
        xt, mt, ht = np.ascontiguousarray(x[:, order]), m[order], h[order]
        mom = node_moments(tree.child, tree.start, tree.end, xt, mt, ht)
        n = m.shape[0]
        acc, phi, dphi = np.empty((3, n)), np.empty(n), np.empty(n)
        if self.method == "direct":
            direct_field(xt, mt, ht, self.soft, acc, phi, dphi)
        else:
            tree_field(tree.child, tree.start, tree.end, tree.leaves, *mom, xt, mt, ht, self.soft, self.theta,
                       self.quadrupole, 2 * tree.depth + 4, acc, phi, dphi)
        acc *= self.G
        phi *= self.G
        dphi *= self.G
        return FieldResult(acc=_scattered(acc, order), phi=_scattered(phi, order), dphi=_scattered(dphi, order))


def _scattered(values, order):
    """values (..., N) in tree order back in the callers' order."""
    out = np.empty_like(values)
    out[..., order] = values
    return out
