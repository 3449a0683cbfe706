"""Leapfrog kick-drift-kick and the time-step criteria (Monaghan 1997)."""
import math

import numpy as np


def leapfrog_step(S, dt, forces):
    """Kick-drift-kick: symplectic for position-only forces, dt^2 energy error.

    Velocity-dependent terms (damping, viscosity, the energy equation) see the predicted
    v_{n+1} = v_{n+1/2} + a_n dt/2; u, when the scene evolves it, is kicked like v.
    """
    if forces.evolves_e:
        return _leapfrog_total_energy(S, dt, forces)
    v_half = S.v + 0.5 * dt * S.a
    u_half = S.u + 0.5 * dt * S.dudt if forces.evolves_u else None
    S.x[:] += dt * v_half
    S.v[:] = v_half + 0.5 * dt * S.a
    if forces.evolves_u:
        S.u[:] = u_half + 0.5 * dt * S.dudt
    # The evaluation re-orders the particles for its neighbour search; the half-step arrays
    # follow them, so the order never leaves it.
    S = forces(S, dt, follow=(v_half,) if u_half is None else (v_half, u_half))
    S.v[:] = v_half + 0.5 * dt * S.a
    if forces.evolves_u:
        S.u[:] = u_half + 0.5 * dt * S.dudt
    return S


def _leapfrog_total_energy(S, dt, forces):
    """Kick-drift-kick on (x, v, e = v^2/2 + u) with S.dudt = de/dt (energy.form: total): e is
    kicked like v, and u = e - v^2/2 given to the equation of state and kept in S.u."""
    half_v2 = lambda v: 0.5 * np.einsum("ki,ki->i", v, v)
    v_half = S.v + 0.5 * dt * S.a
    e_half = S.u + half_v2(S.v) + 0.5 * dt * S.dudt
    S.x[:] += dt * v_half
    S.v[:] = v_half + 0.5 * dt * S.a
    S.u[:] = e_half + 0.5 * dt * S.dudt - half_v2(S.v)
    S = forces(S, dt, follow=(v_half, e_half))   # the half-step arrays follow the re-ordering
    S.v[:] = v_half + 0.5 * dt * S.a
    S.u[:] = e_half + 0.5 * dt * S.dudt - half_v2(S.v)
    return S


def courant_dt(S, cfl):
    """cfl min_i h_i / v_sig,i: the Courant step (inf when nothing propagates).

    v_sig,i is the pair terms' signal speed, at least the sound speed; where no term gave one
    (no pressure), the sound speed alone. With one h for all, this is cfl h / max v_sig."""
    vsig = S.vsig if S.vsig.size and S.vsig.max() > 0.0 else S.cs
    moving = vsig > 0.0
    if not moving.any():
        return math.inf
    return cfl * float(np.min(S.h[moving] / vsig[moving]))


def force_dt(S, factor):
    """``factor min_i sqrt(h_i / |a_i|)``: the force criterion (inf without forces)."""
    a = np.sqrt(np.sum(S.a * S.a, axis=0))
    pushed = a > 0.0
    if not pushed.any():
        return math.inf
    return factor * math.sqrt(float(np.min(S.h[pushed] / a[pushed])))
