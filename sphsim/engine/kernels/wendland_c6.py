"""Wendland C6 (Wendland 1995; Dehnen & Aly 2012, MNRAS 425, 1068), support H = 2h.

With s = q/2: 2D/3D f = (1 - s)^8 (1 + 8s + 25s^2 + 32s^3), SIGMA = 39/(14 pi), 1365/(512 pi);
1D (its own C6 function) f = (1 - s)^7 (1 + 7s + 19s^2 + 21s^3), SIGMA = 55/64.
Dehnen & Aly's sigma (for W = sigma H^-d f(r/H)) divided by 2^d; tests/test_kernels.py
integrates each to one. Stable against pairing at any neighbour count, like C4.
"""
import math

from sphsim.engine.jit import jit_term

SUPPORT = 2.0
# eta for variable_h: the kernel width (Dehnen & Aly's table 1: H/sigma = 2.449 against the M4
# spline's 1.825 in 3D) the M4 spline has at eta = 1.2.
ETA = 1.6
SIGMA = (55.0 / 64.0, 39.0 / (14.0 * math.pi), 1365.0 / (512.0 * math.pi))
W_DWQ = {1: "w_dwq_1d"}


@jit_term
def w_dwq(q):
    """(f, f'/q) for 2D/3D: f'/q = -5.5 (1 - s)^7 (1 + 7s + 16s^2)."""
    if q < 2.0:
        s = 0.5 * q
        t = 1.0 - s
        t7 = t * t * t * t * t * t * t
        return t7 * t * (1.0 + s * (8.0 + s * (25.0 + 32.0 * s))), -5.5 * t7 * (1.0 + s * (7.0 + 16.0 * s))
    return 0.0, 0.0


@jit_term
def w_dwq_1d(q):
    """(f, f'/q) for 1D: f'/q = -1.5 (1 - s)^6 (3 + 18s + 35s^2)."""
    if q < 2.0:
        s = 0.5 * q
        t = 1.0 - s
        t6 = t * t * t * t * t * t
        return t6 * t * (1.0 + s * (7.0 + s * (19.0 + 21.0 * s))), -1.5 * t6 * (3.0 + s * (18.0 + 35.0 * s))
    return 0.0, 0.0
