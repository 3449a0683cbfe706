"""Stars held by their own gravity (3D, the self_gravity effect): a ball of equal-mass particles
cut from a cubic lattice and stretched radially to a mass profile M(r), at rest.

Stretching keeps the lattice's spacing locally even (no Poisson noise to relax away), and
placing the mass where the profile puts it means the relaxation only fixes the small errors
of the stretched lattice. The N lattice points nearest the centre are taken (ties by index),
so particles.n is exact; point k, at lattice radius s_k, goes to the radius where M(r)/M is the
fraction (s_k / s_N)^3 of a uniform ball.
"""
import numpy as np

from sphsim.errors import ConfigError
from sphsim.scene.resolution import UNIT_BALL_VOLUME
from sphsim.scene.toy_star import fixed_h_or

COUNT_KEY = "particles.n"


def particle_count(scene):
    return scene.particles.n


def mean_spacing(scene):
    """(V/N)^(1/3) of the ball of radius star.radius the particles start in."""
    return scene.star.radius * (UNIT_BALL_VOLUME[2] / scene.particles.n) ** (1.0 / 3.0)


def smoothing_length(scene):
    """h: kernel.neighbours or kernel.h where given, else the kernel's ETA x kernel.h_factor x the
    mean spacing (variable h starts from it)."""
    from sphsim.engine import kernels

    eta = kernels.kernel_module(scene.kernel.kind).ETA
    return float(fixed_h_or(scene, lambda: eta * scene.kernel.h_factor * mean_spacing(scene)))


def parameters(scene, derived):
    """What a star scene stores beside the scene: h, its rule, and the exact values (derived.extra)."""
    return {"kernel.h": derived.h, "kernel.h_rule": str(scene.kernel.h), **derived.extra}


def stretched_ball(n, radius, mass_fraction):
    """(3, n) positions: the n lattice points nearest the centre, stretched to `mass_fraction`
    (a function of (r, radius) -> M(r)/M on [0, radius])."""
    from sphsim.analysis.self_gravity import radius_of_mass_fraction

    x = lattice_ball(n)
    s = np.sqrt((x * x).sum(axis=0))
    edge = (3.0 * n / (4.0 * np.pi)) ** (1.0 / 3.0)   # unit spacing: the ball holding n cells
    r = radius_of_mass_fraction(np.minimum((s / edge) ** 3, 1.0), mass_fraction, radius)
    return x * np.where(s > 0, r / np.where(s > 0, s, 1.0), 0.0)


def lattice_ball(n):
    """The n points of the unit-spacing cubic lattice (cell centres) nearest the origin."""
    half = int(np.ceil((3.0 * n / (4.0 * np.pi)) ** (1.0 / 3.0))) + 2
    axis = np.arange(-half, half) + 0.5
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij")).reshape(3, -1)
    r2 = (grid * grid).sum(axis=0)
    keep = np.argsort(r2, kind="stable")[:n]
    return np.ascontiguousarray(grid[:, np.sort(keep)])


def check_3d(scene):
    if scene.dim != 3:
        raise ConfigError(f"dim: the {scene.scene} scene is a star under its own gravity, 3D only (got dim = {scene.dim})")
    if "self_gravity" not in scene.effects:
        raise ConfigError(f"effects: the {scene.scene} scene is held by self_gravity; add it to effects")
