"""Toy-star gravity -lambda x towards the origin (Monaghan & Price 2004, MNRAS 350, 1449).

The lecture's mutual potential ``(lambda/4) sum_ij m_i m_j |x_i - x_j|^2`` reduces to this in the
centre-of-mass frame with lambda M folded into lambda, as in Mocz (2011) and the lecture's code.
"""
import math
from typing import NamedTuple

import numpy as np

from sphsim.engine.jit import jit_term

STAGE = "particle"
NEEDS_EOS = False


class ToyGravityParams(NamedTuple):
    lam: float


def params(scene, derived):
    return ToyGravityParams(lam=derived.lam)


@jit_term
def term(i, S, prm):
    """-lambda x_i; adds to dv_i/dt."""
    return -prm.lam * S.x[0, i], -prm.lam * S.x[1, i], -prm.lam * S.x[2, i], 0.0, 0.0


def potential_energy(S, prm):
    """``sum_i m_i lambda |x_i|^2 / 2``."""
    return 0.5 * prm.lam * float(np.sum(S.m * np.sum(S.x * S.x, axis=0)))


MAX_DT_RULE = "time.force_factor / sqrt(lambda)"   # how max_dt reads, for the warning a too-large fixed dt gets


def max_dt(prm, factor):
    """factor / sqrt(lambda): the oscillation in the potential resolved whatever h is."""
    return factor / math.sqrt(prm.lam) if prm.lam > 0 else math.inf
