"""The lecture's mutual toy gravity ``Phi = (lambda/4) sum_i sum_j m_i m_j |x_i - x_j|^2``.

Every particle is pulled to the centre of mass X of the whole system: a_i = -lambda (x_i - X),
with the total mass folded into lambda as in toy_gravity. The pull sums to zero and is central
about X, so with nu = 0 total momentum and angular momentum are conserved. X is refreshed
before every force evaluation (prepare).
"""
import math
from typing import NamedTuple

import numpy as np

from sphsim.analysis import measures
from sphsim.engine.jit import jit_term

STAGE = "particle"
NEEDS_EOS = False


class MutualGravityParams(NamedTuple):
    lam: float
    cx: float
    cy: float
    cz: float


def params(scene, derived):
    return MutualGravityParams(lam=derived.lam, cx=0.0, cy=0.0, cz=0.0)


def centre_of_mass(S):
    return measures.centre_of_mass(S.m, S.x)


def prepare(S, prm):
    """prm with the current centre of mass."""
    cx, cy, cz = centre_of_mass(S)
    return prm._replace(cx=float(cx), cy=float(cy), cz=float(cz))


@jit_term
def term(i, S, prm):
    """-lambda (x_i - X); adds to dv_i/dt."""
    return (-prm.lam * (S.x[0, i] - prm.cx), -prm.lam * (S.x[1, i] - prm.cy),
            -prm.lam * (S.x[2, i] - prm.cz), 0.0, 0.0)


def potential_energy(S, prm):
    """``(lambda/2) sum_i m_i |x_i - X|^2``, equal to Phi with the total mass folded into lambda."""
    d = S.x - centre_of_mass(S)[:, None]
    return 0.5 * prm.lam * float(np.sum(S.m * np.sum(d * d, axis=0)))


MAX_DT_RULE = "time.force_factor / sqrt(lambda)"   # how max_dt reads, for the warning a too-large fixed dt gets


def max_dt(prm, factor):
    """factor / sqrt(lambda): the oscillation about the centre of mass resolved whatever h is."""
    return factor / math.sqrt(prm.lam) if prm.lam > 0 else math.inf
