"""Ideal-gas equation of state P = (gamma - 1) rho u, with u evolved by the energy equation.

With gamma = 1 + 1/n and u = n k rho^(1/n) it gives the polytrope's pressure k rho^(1 + 1/n),
which is how a relaxed polytropic star starts an adiabatic run.
"""
import math
from typing import NamedTuple

from sphsim.engine.jit import jit_term


class IdealGasParams(NamedTuple):
    gamma: float


def params(scene, derived):
    return IdealGasParams(gamma=gamma_of(scene))


def gamma_of(scene):
    from sphsim.analysis.exact import adiabatic_index

    return adiabatic_index(scene.eos.gamma, scene.eos.n)


def start(S, scene):
    """Hook at t = 0: a gas the scene gave no u starts on its polytrope, u = n k rho^(1/n)
    (filled in place). Returns whether it did, so the forces are evaluated again."""
    if S.u.any():
        return False
    S.u[:] = scene.eos.n * scene.eos.k * S.rho ** (1.0 / scene.eos.n)
    return True


@jit_term
def eos(i, S, prm):
    """(P, u, c) of particle i from its density and internal energy."""
    u = S.u[i]
    p = (prm.gamma - 1.0) * S.rho[i] * u
    return p, u, math.sqrt(prm.gamma * (prm.gamma - 1.0) * max(u, 0.0))
