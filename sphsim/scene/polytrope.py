"""A star of polytropic gas (P = K rho^2, n = 1) held by its own gravity, relaxed with damping
into the Lane-Emden profile rho = rho_c sin(xi)/xi, xi = pi r/R, R = sqrt(pi K / (2 G))
(sphsim.analysis.self_gravity): the self-gravitating counterpart of the lecture's toy star.

The start is the stretched lattice of sphsim.scene.sphere at the exact mass profile, at rest;
`star.radius` is where it starts (the exact radius follows from eos.k and gravity.G alone, as
the toy star's follows from lambda), `star.mass` its mass. The run is the relaxation: damping
takes out the oscillation the stretched lattice starts with (sphsim verify --case polytrope
compares the end with the exact profile).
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


def derive(scene):
    check_3d(scene)
    if scene.eos.kind != "polytropic" or scene.eos.n != 1.0:
        raise ConfigError(f"eos: the polytrope scene is the n = 1 polytrope (eos.kind: polytropic, eos.n: 1; "
                          f"got {scene.eos.kind}, n = {scene.eos.n:g}), whose Lane-Emden profile is exact")
    h = smoothing_length(scene)
    radius = exact.polytrope_radius(scene.eos.k, scene.gravity.G)
    extra = {"particles.mass": scene.star.mass / scene.particles.n, "exact.radius": radius,
             "exact.central_density": exact.polytrope_central_density(scene.star.mass, radius),
             "exact.mass": scene.star.mass, "exact.k": scene.eos.k, "exact.n": 1.0, "exact.G": scene.gravity.G}
    return with_smoothing(scene, Derived(lam=0.0, h=h, mass=scene.star.mass, radius=radius, extra=extra))


def initial_state(scene, derived, relax):
    n = scene.particles.n
    x = stretched_ball(n, scene.star.radius, exact.polytrope_mass_fraction)
    return new_particles(x, 0.0 * x, np.full(n, scene.star.mass / n), derived.h), {}
