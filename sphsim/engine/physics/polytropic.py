"""Polytropic equation of state P = k rho^(1 + 1/n) (toy stars, Monaghan & Price 2004).

Specific internal energy u = P / ((gamma - 1) rho) = n k rho^(1/n); sound speed
c^2 = gamma P / rho.
"""
import math
from typing import NamedTuple

from sphsim.engine.jit import jit_term


class PolytropicParams(NamedTuple):
    k: float
    n: float


def params(scene, derived):
    return PolytropicParams(k=scene.eos.k, n=scene.eos.n)


@jit_term
def eos(i, S, prm):
    """(P, u, c) of particle i from its density."""
    rho = S.rho[i]
    gamma = 1.0 + 1.0 / prm.n
    p = prm.k * rho**gamma
    return p, prm.n * p / rho, math.sqrt(gamma * p / rho)
