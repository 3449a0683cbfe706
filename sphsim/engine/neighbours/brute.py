"""O(N^2) neighbour search: the reference the cell list is tested against."""
import numpy as np


def neighbour_lists(x, dim, cut):
    """Sorted indices j with ``|x_i - x_j| < cut``, for every i (self included)."""
    d2 = ((x[:dim, :, None] - x[:dim, None, :]) ** 2).sum(axis=0)
    return [np.flatnonzero(row < cut * cut) for row in d2]
