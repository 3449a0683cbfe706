"""Wendland C2 (Wendland 1995; Dehnen & Aly 2012, MNRAS 425, 1068), support H = 2h.

With s = q/2: 2D/3D f = (1 - s)^4 (1 + 4s), SIGMA = 7/(4 pi), 21/(16 pi);
1D (its own C2 function) f = (1 - s)^3 (1 + 3s), SIGMA = 5/8.
"""
import math

from sphsim.engine.jit import jit_term

SUPPORT = 2.0
# eta for variable_h: the kernel width of the M4 spline at eta = 1.2 (see kernels/cubic.py).
ETA = 1.3
SIGMA = (5.0 / 8.0, 7.0 / (4.0 * math.pi), 21.0 / (16.0 * math.pi))
W_DWQ = {1: "w_dwq_1d"}


@jit_term
def w_dwq(q):
    """(f, f'/q) for 2D/3D: f'/q = -5 (1 - q/2)^3."""
    if q < 2.0:
        t = 1.0 - 0.5 * q
        return t * t * t * t * (1.0 + 2.0 * q), -5.0 * t * t * t
    return 0.0, 0.0


@jit_term
def w_dwq_1d(q):
    """(f, f'/q) for 1D: f = (1 - q/2)^3 (1 + 1.5q), f'/q = -3 (1 - q/2)^2."""
    if q < 2.0:
        t = 1.0 - 0.5 * q
        return t * t * t * (1.0 + 1.5 * q), -3.0 * t * t
    return 0.0, 0.0
