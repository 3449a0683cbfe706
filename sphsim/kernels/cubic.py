"""M4 cubic spline (Monaghan & Lattanzio 1985, A&A 149, 135). Support radius 2h."""
import math

from sphsim._jit import jit_term

SUPPORT = 2.0
# eta for variable_h: h = ETA (m/rho)^(1/d) gives this kernel the width (standard deviation)
# the M4 cubic spline has at the conventional eta = 1.2 (about 18 neighbours in 2D, 58 in 3D).
ETA = 1.2
SIGMA = (2.0 / 3.0, 10.0 / (7.0 * math.pi), 1.0 / math.pi)


@jit_term
def w_dwq(q):
    """(f, f'/q): f = 1 - 1.5q^2 + 0.75q^3 (q < 1), 0.25(2 - q)^3 (1 <= q < 2)."""
    if q < 1.0:
        return 1.0 - 1.5 * q * q + 0.75 * q * q * q, -3.0 + 2.25 * q
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * t * t * t, -0.75 * t * t / q
    return 0.0, 0.0
