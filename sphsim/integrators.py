"""Leapfrog kick-drift-kick and the time-step criteria (Monaghan 1997)."""
import math

import numpy as np

from sphsim.particles import gather


def leapfrog_step(S, dt, forces):
    """Kick-drift-kick: symplectic for position-only forces, dt^2 energy error.

    Velocity-dependent terms (damping, viscosity, the energy equation) see the predicted
    v_{n+1} = v_{n+1/2} + a_n dt/2; u, when the scene evolves it, is kicked like v.
    """
    v_half = S.v + 0.5 * dt * S.a
    u_half = S.u + 0.5 * dt * S.dudt if forces.evolves_u else None
    S.x[:] += dt * v_half
    S.v[:] = v_half + 0.5 * dt * S.a
    if forces.evolves_u:
        S.u[:] = u_half + 0.5 * dt * S.dudt
    S, order = forces(S)
    S.v[:] = gather(v_half, order) + 0.5 * dt * S.a
    if forces.evolves_u:
        S.u[:] = gather(u_half, order) + 0.5 * dt * S.dudt
    return S


def signal_speed(S):
    """Largest signal speed: from the pair terms, or the sound speed if no pair term gave one."""
    vsig = float(S.vsig.max()) if S.vsig.size else 0.0
    if vsig > 0.0:
        return vsig
    return float(S.cs.max()) if S.cs.size else 0.0


def courant_dt(S, h, cfl):
    """cfl h / v_sig: the Courant step (inf when nothing propagates)."""
    vsig = signal_speed(S)
    return cfl * h / vsig if vsig > 0.0 else math.inf


def force_dt(S, h, factor):
    """factor sqrt(h / |a|max): the force criterion (inf without forces)."""
    a_max = math.sqrt(float(np.max(np.sum(S.a * S.a, axis=0)))) if S.m.size else 0.0
    return factor * math.sqrt(h / a_max) if a_max > 0.0 else math.inf
