"""Lucy's bell-shaped quartic (Lucy 1977, AJ 82, 1013). Support radius h (not 2h)."""
import math

from sphsim.engine.jit import jit_term

SUPPORT = 1.0
# eta for variable_h: the kernel width of the M4 spline at eta = 1.2 (see kernels/cubic.py).
ETA = 2.3
SIGMA = (5.0 / 4.0, 5.0 / math.pi, 105.0 / (16.0 * math.pi))


@jit_term
def w_dwq(q):
    """(f, f'/q): f = (1 + 3q)(1 - q)^3, f'/q = -12 (1 - q)^2, for q < 1."""
    if q < 1.0:
        t = 1.0 - q
        return (1.0 + 3.0 * q) * t * t * t, -12.0 * t * t
    return 0.0, 0.0
