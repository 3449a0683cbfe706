"""Neighbour search. Knows nothing of physics: positions (and smoothing lengths) in, ranges out.

May import: `sphsim.engine.jit` only; nothing of the kernels, the physics, the smoothing schemes
or the loops (import-linter contracts in pyproject.toml).
"""
from typing import NamedTuple

import numpy as np


class Ranges(NamedTuple):
    """What the pair loops read: particle i's candidates are the index ranges
    [ranges[r, 0], ranges[r, 1]) for r in first[g] .. first[g + 1] - 1, g = group_of[i]."""
    group_of: np.ndarray   # (N,) int64
    first: np.ndarray      # (n_groups + 1,) int64
    ranges: np.ndarray     # (n_ranges, 2) int64


class Lists(NamedTuple):
    """Per-particle neighbour lists: particle i's candidates are neighbours[first[i]:first[i + 1]],
    in increasing index (sphsim.engine.neighbours.lists)."""
    first: np.ndarray        # (N + 1,) int64
    neighbours: np.ndarray   # (M,) uint32
