"""Artificial viscosity with a per-particle alpha_i: the Cullen & Dehnen (2010, MNRAS 408, 669)
switch, in the form of Price et al. (2018, PASA 35, e031, eqs. 39-42).

Why this one and not Morris & Monaghan (1997): their source term max(-div v, 0) is on wherever
the flow converges, so a steady compression or the shear of a vortex keeps alpha up; Cullen &
Dehnen switch on where the convergence *grows* (d(div v)/dt < 0, a shock arriving) and scale it
by a Balsara-type limiter (div v)^2 / ((div v)^2 + (curl v)^2), so a rotating flow (the Gresho
vortex) decays to alpha_min within a few h / c.

Before each force pass (update), from div v and curl v of the gather form (the generated
velocity_gradients driver, sphsim.engine.scheme):

    A_i = xi_i max(-d(div v)_i/dt, 0)      (finite difference from the last evaluation)
    alpha_loc = alpha_max h_i^2 A_i / (h_i^2 A_i + c_i^2)
    alpha_i = alpha_loc where it exceeds alpha_i, else alpha_loc + (alpha_i - alpha_loc) exp(-dt / tau_i),
    tau_i = h_i / (decay c_i)

The pair term is Monaghan's (sphsim.engine.physics.viscosity) with alpha_ij the pair mean and
beta_ij = beta_factor alpha_ij. alpha and the last div v are carried (snapshots, resume).
Under `kernel.gradient: iad`, div v and curl v come from the corrected gradients (the generated
corrected_gradients pass), exact for a linear velocity field: a rigid rotation has div v = 0.

`viscosity_switch.kind: balsara` instead limits a constant alpha_max by Balsara's (1995) factor,
alpha_i = alpha_max abs(div v) / (abs(div v) + abs(curl v) + 1e-4 c_i / h_i), with no memory: the older
limiter, for comparison (it keeps a shock's full alpha, and a shear's is cut by its curl).
"""
import math
from typing import NamedTuple

import numpy as np

from sphsim.engine.jit import jit, jit_term
from sphsim.engine.physics.viscosity import monaghan, monaghan_corrected, monaghan_reconstructed
from sphsim.errors import ConfigError

STAGE = "pair"
NEEDS_EOS = True
SIGNAL_SPEED = True
GRADIENTS = True   # the scheme emits a velocity_gradients driver; Forces calls update() with it
# The pair term is viscosity's: its source is part of the generated module's fingerprint too.
USES = ("sphsim.engine.physics.viscosity",)


class ViscositySwitchParams(NamedTuple):
    alpha: np.ndarray        # (N,) per particle, in the state's order
    div_before: np.ndarray   # (N,) div v of the last evaluation (NaN: none yet)
    alpha_max: float
    alpha_min: float
    beta_factor: float
    decay: float
    balsara: bool
    gradv: np.ndarray      # (9, N) dv_a/dx_c in row 3a + c, from the corrected pass (else empty)


def params(scene, derived):
    if "viscosity" in scene.effects:
        raise ConfigError("effects: viscosity and viscosity_switch are two forms of one term; name one")
    cfg = scene.viscosity_switch
    if cfg.velocity == "reconstructed" and scene.kernel.gradient != "iad":
        raise ConfigError("viscosity_switch.velocity: reconstructed needs the corrected gradients; set kernel.gradient: iad")
    empty = np.zeros(0)
    return ViscositySwitchParams(alpha=empty, div_before=empty, alpha_max=cfg.alpha_max,
                                 alpha_min=cfg.alpha_min, beta_factor=cfg.beta_factor, decay=cfg.decay,
                                 balsara=cfg.kind == "balsara", gradv=np.zeros((9, 0)))


def update(S, prm, divv, curl, dt, order, gradv=None):
    """prm with each particle's alpha for this force pass (arrays re-ordered with the state by
    `order`, None where it kept its order). A first evaluation starts every alpha at alpha_min:
    started at alpha_max it decays over tau = h / (decay c), longer than a Sod run in the cold
    gas (measured: 0.69 ahead of the shock at t = 0.2); a shock present at t = 0 switches it on
    from the second evaluation, when d(div v)/dt first exists."""
    n = S.m.size
    alpha, before = prm.alpha, prm.div_before
    if alpha.size != n:
        alpha, before = np.full(n, prm.alpha_min), np.full(n, np.nan)
    elif order is not None:
        alpha, before = alpha[order], before[order]
    new_alpha = np.empty(n)
    if prm.balsara:
        _balsara(divv, curl, S.h, S.cs, prm.alpha_max, new_alpha)
    else:
        _switch(alpha, before, divv, curl, S.h, S.cs, dt if dt else 0.0, prm.alpha_max, prm.alpha_min,
                prm.decay, new_alpha)
    if gradv is not None:   # this pass's, in this state's order: nothing to carry
        prm = prm._replace(gradv=gradv)
    return prm._replace(alpha=new_alpha, div_before=divv.copy())


@jit
def _switch(alpha, before, divv, curl, h, cs, dt, alpha_max, alpha_min, decay, out):
    for i in range(alpha.shape[0]):
        rate = (divv[i] - before[i]) / dt if dt > 0.0 and before[i] == before[i] else 0.0
        d2 = divv[i] * divv[i]
        limiter = d2 / (d2 + curl[i] * curl[i]) if d2 > 0.0 else 0.0
        a = limiter * max(-rate, 0.0) * h[i] * h[i]
        c2 = cs[i] * cs[i]
        local = alpha_max * a / (a + c2) if a + c2 > 0.0 else 0.0
        local = max(local, alpha_min)
        if local >= alpha[i] or cs[i] <= 0.0:
            out[i] = local
        else:
            out[i] = local + (alpha[i] - local) * math.exp(-dt * decay * cs[i] / h[i])


@jit
def _balsara(divv, curl, h, cs, alpha_max, out):
    for i in range(divv.shape[0]):
        d = abs(divv[i])
        bottom = d + abs(curl[i]) + 1e-4 * cs[i] / h[i]
        out[i] = alpha_max * d / bottom if bottom > 0.0 else alpha_max


def carried(prm):
    """What a resumed run needs to switch as the uninterrupted one did."""
    return {} if prm.alpha.size == 0 else {"alpha": prm.alpha, "div_before": prm.div_before}


def restore(prm, carried):
    if "alpha" in carried and "div_before" in carried:
        return prm._replace(alpha=np.array(carried["alpha"], dtype=np.float64),
                            div_before=np.array(carried["div_before"], dtype=np.float64))
    return prm


@jit_term
def term(i, j, dx, dy, dz, w, Fi, Fj, h, S, prm):
    """-m_j Pi_ij grad_i W_ij with alpha_ij = (alpha_i + alpha_j)/2 (and its heating)."""
    alpha = 0.5 * (prm.alpha[i] + prm.alpha[j])
    return monaghan(i, j, dx, dy, dz, Fi, Fj, h, S, alpha, prm.beta_factor * alpha)


def term_name(scene):
    """The pair term the loops call where it is not `term` or `term_corrected`: the reconstructed
    one, chosen when the module is generated (a branch on it in the pair loop measured 8x slower
    for both forms: 0.26 s against 0.03 s a pass at 64^2, C6, 1 thread)."""
    return "term_reconstructed" if scene.viscosity_switch.velocity == "reconstructed" else None


@jit_term
def term_corrected(i, j, dx, dy, dz, w, Fi, Fj, gi, gj, h, S, prm):
    """The same with the corrected gradients (kernel.gradient: iad)."""
    alpha = 0.5 * (prm.alpha[i] + prm.alpha[j])
    return monaghan_corrected(i, j, dx, dy, dz, gi, gj, h, S, alpha, prm.beta_factor * alpha)


@jit_term
def term_reconstructed(i, j, dx, dy, dz, w, Fi, Fj, gi, gj, h, S, prm):
    """The same on velocities reconstructed at the pair's midpoint (viscosity_switch.velocity:
    reconstructed), from grad v x_ij of each side."""
    alpha = 0.5 * (prm.alpha[i] + prm.alpha[j])
    g = prm.gradv
    ri = (g[0, i] * dx + g[1, i] * dy + g[2, i] * dz, g[3, i] * dx + g[4, i] * dy + g[5, i] * dz,
          g[6, i] * dx + g[7, i] * dy + g[8, i] * dz)
    rj = (g[0, j] * dx + g[1, j] * dy + g[2, j] * dz, g[3, j] * dx + g[4, j] * dy + g[5, j] * dz,
          g[6, j] * dx + g[7, j] * dy + g[8, j] * dz)
    return monaghan_reconstructed(i, j, dx, dy, dz, gi, gj, ri, rj, h, S, alpha, prm.beta_factor * alpha)
