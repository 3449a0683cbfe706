"""A toy star from a random cloud (the lecture's Simulation 1; Monaghan & Price 2004).

Particles are placed uniformly at random in a segment, disc or ball of radius R, each of
mass M/N, at rest. The star settles (with damping) into the exact polytrope under -lambda x.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from sphsim.analytic import toy_star_lambda, toy_star_radius
from sphsim.config import AUTO
from sphsim.particles import new_particles

# The lecture's rule h = 0.04/sqrt(N/1000) (2D, R = 0.75) gives N (2h/R)^2 = 1000 (0.08/0.75)^2
# expected neighbours within 2h in a uniform disc. h = (R/2)(K/N)^(1/d) keeps that count K in any
# dimension and reduces to the lecture's rule exactly in 2D at R = 0.75.
NEIGHBOURS_WITHIN_2H = 1000.0 * (0.08 / 0.75) ** 2


SECTIONS = ("particles", "star")


@dataclass(frozen=True)
class Derived:
    lam: float      # toy-gravity constant actually used
    h: float        # smoothing length actually used
    mass: float     # mass of the exact star the run settles into
    radius: float   # its equilibrium radius under lam
    extra: dict = field(default_factory=dict)   # more resolved values for /Parameters


def auto_smoothing_length(radius, n, dim):
    """h = (R/2) (K/N)^(1/d): the lecture's 0.04/sqrt(N/1000) generalised to d dimensions."""
    return 0.5 * radius * (NEIGHBOURS_WITHIN_2H / n) ** (1.0 / dim)


def derive(scene):
    star, eos, d = scene.star, scene.eos, scene.dim
    lam = scene.toy_gravity.lam
    if lam == AUTO:
        lam = toy_star_lambda(star.mass, star.radius, eos.k, eos.n, d)
    h = scene.kernel.h
    if h == AUTO:
        h = auto_smoothing_length(star.radius, scene.particles.n, d)
    return Derived(lam=float(lam), h=float(h), mass=star.mass,
                   radius=toy_star_radius(star.mass, lam, eos.k, eos.n, d),
                   extra={"particles.mass": star.mass / scene.particles.n,
                          "star.equilibrium_radius": toy_star_radius(star.mass, lam, eos.k, eos.n, d)})


def random_in_ball(rng, n, dim, radius):
    """n points uniform in the d-ball of `radius`, as a (3, n) array (unused axes zero)."""
    x = np.zeros((3, n))
    direction = rng.standard_normal((dim, n))
    direction /= np.linalg.norm(direction, axis=0)
    x[:dim] = radius * rng.random(n) ** (1.0 / dim) * direction
    return x


def initial_state(scene, derived):
    n = scene.particles.n
    rng = np.random.default_rng(scene.particles.seed)
    x = random_in_ball(rng, n, scene.dim, scene.star.radius)
    return new_particles(x, np.zeros((3, n)), np.full(n, scene.star.mass / n), derived.h), {}
