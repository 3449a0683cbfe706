"""Wendland C4 (Wendland 1995; Dehnen & Aly 2012, MNRAS 425, 1068), support H = 2h.

With s = q/2: 2D/3D f = (1 - s)^6 (1 + 6s + 35s^2/3), SIGMA = 9/(4 pi), 495/(256 pi);
1D (its own C4 function) f = (1 - s)^5 (1 + 5s + 8s^2), SIGMA = 3/4.
Dehnen & Aly's sigma (for W = sigma H^-d f(r/H)) divided by 2^d; tests/test_kernels.py
integrates each to one. Unlike the B-splines, its Fourier transform is positive, so a lattice
does not pair up at large neighbour counts (tested at 100+ neighbours).
"""
import math

from sphsim.engine.jit import jit_term

SUPPORT = 2.0
# eta for variable_h: the kernel width (standard deviation, Dehnen & Aly's table 1: H/sigma =
# 2.207 against the M4 spline's 1.825 in 3D) the M4 spline has at eta = 1.2.
ETA = 1.45
SIGMA = (3.0 / 4.0, 9.0 / (4.0 * math.pi), 495.0 / (256.0 * math.pi))
W_DWQ = {1: "w_dwq_1d"}


@jit_term
def w_dwq(q):
    """(f, f'/q) for 2D/3D: f'/q = -(14/3) (1 - s)^5 (1 + 5s)."""
    if q < 2.0:
        s = 0.5 * q
        t = 1.0 - s
        t5 = t * t * t * t * t
        return t5 * t * (1.0 + 6.0 * s + 35.0 / 3.0 * s * s), -14.0 / 3.0 * t5 * (1.0 + 5.0 * s)
    return 0.0, 0.0


@jit_term
def w_dwq_1d(q):
    """(f, f'/q) for 1D: f'/q = -3.5 (1 - s)^4 (1 + 4s)."""
    if q < 2.0:
        s = 0.5 * q
        t = 1.0 - s
        t4 = t * t * t * t
        return t4 * t * (1.0 + 5.0 * s + 8.0 * s * s), -3.5 * t4 * (1.0 + 4.0 * s)
    return 0.0, 0.0
