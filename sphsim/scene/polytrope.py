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
from sphsim.scene.resolution import UNIT_BALL_VOLUME, with_smoothing
from sphsim.scene.sphere import check_3d, stretched_ball
from sphsim.scene.toy_star import Derived, fixed_h_or

SECTIONS = ("particles", "star")
COUNT_KEY = "particles.n"


def particle_count(scene):
    return scene.particles.n


def mean_spacing(scene):
    return scene.star.radius * (UNIT_BALL_VOLUME[2] / scene.particles.n) ** (1.0 / 3.0)


def derive(scene):
    check_3d(scene)
    if scene.eos.kind != "polytropic" or scene.eos.n != 1.0:
        raise ConfigError(f"eos: the polytrope scene is the n = 1 polytrope (eos.kind: polytropic, eos.n: 1; "
                          f"got {scene.eos.kind}, n = {scene.eos.n:g}), whose Lane-Emden profile is exact")
    from sphsim.engine import kernels

    eta = kernels.kernel_module(scene.kernel.kind).ETA
    h = fixed_h_or(scene, lambda: eta * scene.kernel.h_factor * mean_spacing(scene))
    radius = exact.polytrope_radius(scene.eos.k, scene.gravity.G)
    extra = {"particles.mass": scene.star.mass / scene.particles.n, "exact.radius": radius,
             "exact.central_density": exact.polytrope_central_density(scene.star.mass, radius),
             "exact.mass": scene.star.mass, "exact.k": scene.eos.k, "exact.n": 1.0, "exact.G": scene.gravity.G}
    return with_smoothing(scene, Derived(lam=0.0, h=float(h), mass=scene.star.mass, radius=radius, extra=extra))


def parameters(scene, derived):
    return {"kernel.h": derived.h, "kernel.h_rule": str(scene.kernel.h), **derived.extra}


def initial_state(scene, derived, relax):
    n = scene.particles.n
    x = stretched_ball(n, scene.star.radius, exact.polytrope_mass_fraction)
    return new_particles(x, 0.0 * x, np.full(n, scene.star.mass / n), derived.h), {}
