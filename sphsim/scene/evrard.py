"""The Evrard (1988, MNRAS 235, 911) collapse: a cold gas sphere, rho = M / (2 pi R^2 r), at rest
with u = 0.05 G M / R (gamma = 5/3), falls in under its own gravity, bounces and shocks; the
field's test of how well a code conserves energy under self-gravity (GADGET-2: Springel 2005,
Phantom: Price et al. 2018 show its energies against time). Units M = R = G = 1 by default.

The start is the stretched lattice of sphsim.scene.sphere at M(r) = M (r/R)^2 (particles.n
of equal mass, star.mass and star.radius the cloud's); its potential energy is -(2/3) G M^2 / R
(sphsim.analysis.self_gravity).
"""
import numpy as np

from sphsim.analysis import self_gravity as exact
from sphsim.engine.particles import new_particles
from sphsim.errors import ConfigError
from sphsim.scene.resolution import with_smoothing
from sphsim.scene.sphere import (COUNT_KEY, check_3d, mean_spacing, parameters, particle_count,  # noqa: F401
                                 smoothing_length, stretched_ball)
from sphsim.scene.toy_star import Derived

SECTIONS = ("particles", "star")
THERMAL = 0.05   # u = THERMAL G M / R


def derive(scene):
    check_3d(scene)
    if scene.eos.kind != "ideal_gas":
        raise ConfigError(f"eos.kind: the evrard scene is an ideal gas (got {scene.eos.kind})")
    h = smoothing_length(scene)
    star, G = scene.star, scene.gravity.G
    extra = {"particles.mass": star.mass / scene.particles.n, "exact.mass": star.mass, "exact.radius": star.radius,
             "exact.G": G, "exact.u": THERMAL * G * star.mass / star.radius,
             "exact.potential_energy": exact.evrard_potential_energy(star.mass, star.radius, G)}
    return with_smoothing(scene, Derived(lam=0.0, h=h, mass=star.mass, radius=star.radius, extra=extra))


def mass_fraction(r, radius):
    return np.clip(np.asarray(r) / radius, 0.0, 1.0) ** 2


def initial_state(scene, derived, relax):
    n, star = scene.particles.n, scene.star
    x = stretched_ball(n, star.radius, mass_fraction)
    u = np.full(n, derived.extra["exact.u"])
    return new_particles(x, 0.0 * x, np.full(n, star.mass / n), derived.h, u=u), {}
