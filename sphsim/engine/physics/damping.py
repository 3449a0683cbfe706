"""Linear drag -nu v that lets a toy star settle (Monaghan & Price 2004)."""
import math
from typing import NamedTuple

from sphsim.engine.jit import jit_term

STAGE = "particle"
NEEDS_EOS = False


class DampingParams(NamedTuple):
    nu: float


def params(scene, derived):
    return DampingParams(nu=scene.damping.nu)


@jit_term
def term(i, S, prm):
    """-nu v_i; adds to dv_i/dt."""
    return -prm.nu * S.v[0, i], -prm.nu * S.v[1, i], -prm.nu * S.v[2, i], 0.0, 0.0


MAX_DT_RULE = "time.force_factor / nu"   # how max_dt reads, for the warning a too-large fixed dt gets


def max_dt(prm, factor):
    """factor / nu: the drag's decay time resolved (explicit drag is unstable past dt = 2/nu)."""
    return factor / prm.nu if prm.nu > 0 else math.inf
