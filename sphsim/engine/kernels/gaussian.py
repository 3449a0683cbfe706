"""Gaussian kernel exp(-q^2) (Gingold & Monaghan 1977, MNRAS 181, 375).

Normalised over all space (SIGMA = pi^(-d/2)); evaluated out to q = 5, where the neglected
tail holds exp(-25) ~ 1e-11 of the mass, far below any discretisation error.
"""
import math

from sphsim.engine.jit import jit_term

SUPPORT = 5.0
# eta for variable_h: the kernel width of the M4 spline at eta = 1.2 (see kernels/cubic.py).
ETA = 0.95
SIGMA = (math.pi**-0.5, 1.0 / math.pi, math.pi**-1.5)


@jit_term
def w_dwq(q):
    """(f, f'/q) = (exp(-q^2), -2 exp(-q^2)) for q < 5."""
    if q < 5.0:
        e = math.exp(-q * q)
        return e, -2.0 * e
    return 0.0, 0.0
