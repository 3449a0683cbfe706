"""Gaussian exp(-q^2) cut at q = 3 and renormalised (the lecture's kernel).

SIGMA_d = 1 / (pi^(d/2) P(d/2, 9)) with P the regularised lower incomplete gamma function:
P(1/2, 9) = erf 3, P(1, 9) = 1 - e^-9, P(3/2, 9) = erf 3 - (6/sqrt(pi)) e^-9.
"""
import math

from sphsim.engine.jit import jit_term

SUPPORT = 3.0
# eta for variable_h: the kernel width of the M4 spline at eta = 1.2 (see kernels/cubic.py).
ETA = 0.95
_E9 = math.exp(-9.0)
SIGMA = (
    1.0 / (math.sqrt(math.pi) * math.erf(3.0)),
    1.0 / (math.pi * (1.0 - _E9)),
    1.0 / (math.pi**1.5 * (math.erf(3.0) - 6.0 / math.sqrt(math.pi) * _E9)),
)


@jit_term
def w_dwq(q):
    """(f, f'/q) = (exp(-q^2), -2 exp(-q^2)) for q < 3, else 0."""
    if q < 3.0:
        e = math.exp(-q * q)
        return e, -2.0 * e
    return 0.0, 0.0
