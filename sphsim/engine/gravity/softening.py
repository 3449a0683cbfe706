"""Kernel-softened gravity of one particle: the field of a mass spread as the SPH kernel W(r, h).

Softening by the kernel itself (Price & Monaghan 2007, MNRAS 374, 1347) makes gravity and the
hydrodynamics see the same mass distribution, and beyond the kernel's support (SUPPORT h) the
field is exactly Newtonian. For a kernel W = SIGMA h^-3 f(q) (3D), the mass fraction inside q is
M(q) = 4 pi SIGMA int_0^q f(s) s^2 ds, and per unit G m:

  acceleration  -(1/h^3) F(q) (x_i - x_j),   F(q) = M(q) / q^3   (finite at q = 0)
  potential     -(1/h) P(q),                 P(q) = 1/S + int_q^S M(s)/s^2 ds   (1/q for q >= S)
  d phi / dh    (1/h^2) D(q),                D(q) = P(q) - M(q)/q   (0 for q >= S)

D is what the softening correction of variable h needs (Price & Monaghan 2007, their zeta:
sphsim.engine.physics.self_gravity_softening).

Every kernel gets the same treatment: F, P and D are tabulated once per run on TABLE_SIZE
intervals of [0, S] and read by linear interpolation (relative error ~1e-7; tests/test_gravity.py
compares the cubic spline's table with its closed form), so a new kernel needs nothing here.
M is integrated by Simpson's rule on a grid FINE times finer and normalised to M(S) = 1 (the
Gaussian's neglected tail beyond q = 5 is 1e-11 of the mass).
"""
from typing import NamedTuple

import numpy as np

from sphsim.engine import kernels
from sphsim.engine.jit import jit, jit_term

TABLE_SIZE = 4096
FINE = 8


class Softening(NamedTuple):
    support: float      # S: the kernel's support in units of h
    step: float         # S / TABLE_SIZE
    table: np.ndarray   # (TABLE_SIZE + 2, 3): F, P and D at q = k step side by side (one index, one
                        # cache line a read); a spare last row, so q just below S reads k + 1 safely

    @property
    def force(self):
        """F at q = k step, k = 0 .. TABLE_SIZE."""
        return self.table[:-1, 0]

    @property
    def potential(self):
        return self.table[:-1, 1]

    @property
    def dh(self):
        return self.table[:-1, 2]


def softening_tables(kernel_name):
    """The tables of kernel `kernel_name` (a key of sphsim.engine.kernels.KERNELS)."""
    module = kernels.kernel_module(kernel_name)
    w_dwq = kernels.kernel_function(kernel_name, 3)
    support = float(module.SUPPORT)
    table = np.empty((TABLE_SIZE + 2, 3))
    table[:-1, 0], table[:-1, 1], table[:-1, 2] = _tables(w_dwq, support, TABLE_SIZE, FINE)
    table[-1] = table[-2]
    return Softening(support=support, step=support / TABLE_SIZE, table=table)


@jit
def _tables(w_dwq, support, size, fine):
    """(F, P, D) on size + 1 points: M(q) by Simpson's rule over `fine` pairs of sub-intervals."""
    n = size * fine * 2
    ds = support / n
    integrand = np.empty(n + 1)
    for k in range(n + 1):
        s = k * ds
        integrand[k] = w_dwq(s)[0] * s * s
    mass = np.zeros(size + 1)
    per = 2 * fine
    for t in range(size):
        acc = 0.0
        for p in range(t * per, (t + 1) * per, 2):
            acc += integrand[p] + 4.0 * integrand[p + 1] + integrand[p + 2]
        mass[t + 1] = mass[t] + acc * ds / 3.0
    total = mass[size]   # int_0^S f s^2 ds: 1 / (4 pi SIGMA) for a normalised kernel
    mass *= 1.0 / total   # M(S) = 1: the whole particle inside its support
    step = support / size
    force = np.empty(size + 1)
    potential = np.empty(size + 1)
    dh = np.empty(size + 1)
    # int_q^S M/s^2 ds by the trapezoid rule from the outside in (M/s^2 is smooth away from 0,
    # where M/s^2 -> 0 linearly); the tables' own interval, so refined as F is
    potential[size] = 1.0 / support
    for t in range(size - 1, -1, -1):
        q0, q1 = t * step, (t + 1) * step
        g0 = mass[t] / (q0 * q0) if t > 0 else 0.0
        g1 = mass[t + 1] / (q1 * q1)
        potential[t] = potential[t + 1] + 0.5 * (g0 + g1) * step
    force[0] = w_dwq(0.0)[0] / (3.0 * total)   # M(q) -> f(0) q^3 / (3 total) as q -> 0
    for t in range(1, size + 1):
        q = t * step
        force[t] = mass[t] / (q * q * q)
        dh[t] = potential[t] - mass[t] / q
    dh[0] = potential[0]
    dh[size] = 0.0
    return force, potential, dh


@jit_term
def softened(soft, q):
    """(F, P, D) at q < S, linear between the table's points."""
    t = q * (1.0 / soft.step)
    k = int(t)
    frac = t - k
    row, nxt = soft.table[k], soft.table[k + 1]
    return (row[0] + frac * (nxt[0] - row[0]), row[1] + frac * (nxt[1] - row[1]),
            row[2] + frac * (nxt[2] - row[2]))
