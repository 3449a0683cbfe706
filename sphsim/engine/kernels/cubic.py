"""M4 cubic spline (Monaghan & Lattanzio 1985, A&A 149, 135). Support radius 2h."""
import math

from sphsim.engine.jit import jit_term

SUPPORT = 2.0
# eta for variable_h: h = ETA (m/rho)^(1/d) gives this kernel the width (standard deviation)
# the M4 cubic spline has at the conventional eta = 1.2 (about 18 neighbours in 2D, 58 in 3D).
ETA = 1.2
# Dimensions whose every-candidate loops take w_dwq_all (sphsim.engine.kernels): in 1D two thirds of a
# cell row's candidates lie inside the support, where the branches cost nothing, and the Sod tube
# measured slower with it (57 steps: 0.06 -> 0.08-0.09 s, three alternations).
BRANCH_FREE_DIMS = (2, 3)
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


@jit_term
def w_dwq_all(q):
    """w_dwq without branches (max and one select), for loops that evaluate every candidate
    (fixed h): the branches kept such loops scalar, the division by q in the outer shell most of
    all. The same values to round-off: 0.25 max(2 - q, 0)^3 - max(1 - q, 0)^3 is the spline's f.
    Measured (2D, N = 1e6, 2 threads, 30 neighbours): density 60 -> 51 ms, force 124 -> 116 ms."""
    a = max(2.0 - q, 0.0)
    b = max(1.0 - q, 0.0)
    g = -3.0 + 2.25 * q if q < 1.0 else -0.75 * a * a / q
    return 0.25 * a * a * a - b * b * b, g
