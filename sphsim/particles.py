"""Struct-of-arrays particle state.

Vectors are stored as (3, N) float64 arrays, one contiguous row per axis (the loops read
x[0, j], x[1, j], ... for consecutive j); axes beyond the scene's dimension stay zero, which
is also the snapshot layout (N x 3, unused axes zero).
"""
from typing import NamedTuple

import numpy as np


class Particles(NamedTuple):
    x: np.ndarray      # (3, N) positions
    v: np.ndarray      # (3, N) velocities
    a: np.ndarray      # (3, N) accelerations
    m: np.ndarray      # (N,) masses
    rho: np.ndarray    # (N,) density
    P: np.ndarray      # (N,) pressure
    u: np.ndarray      # (N,) specific internal energy
    cs: np.ndarray     # (N,) sound speed
    dudt: np.ndarray   # (N,) du/dt
    vsig: np.ndarray   # (N,) largest signal speed to a neighbour (Courant step)
    h: np.ndarray      # (N,) smoothing length
    ids: np.ndarray    # (N,) int64 particle IDs, follow particles through every re-ordering


def new_particles(x, v, m, h, u=None, ids=None):
    """A state from positions (3, N), velocities (3, N), masses (N,) and smoothing length."""
    n = x.shape[1]
    zeros = lambda: np.zeros(n)
    return Particles(
        x=np.ascontiguousarray(x, dtype=np.float64),
        v=np.ascontiguousarray(v, dtype=np.float64),
        a=np.zeros((3, n)),
        m=np.ascontiguousarray(m, dtype=np.float64),
        rho=zeros(), P=zeros(),
        u=zeros() if u is None else np.array(u, dtype=np.float64),
        cs=zeros(), dudt=zeros(), vsig=zeros(),
        h=np.broadcast_to(np.asarray(h, dtype=np.float64), (n,)).copy(),
        ids=np.arange(n, dtype=np.int64) if ids is None else np.asarray(ids, dtype=np.int64),
    )


def permute(S, order):
    """The same particles in `order` (each array gathered along its particle axis)."""
    return Particles(*(np.ascontiguousarray(arr[..., order]) for arr in S))
