"""The Sod (1978) shock tube in 1D: two ideal-gas states at rest meeting at x = 0.

Equal-mass particles on two lattices (spacing m/rho on each side) from -half_width to
+half_width, so the density jump is carried by the spacing. The tube is wide enough (default
+-1) that its free ends stay outside the region compared with the exact solution (``|x| < 0.5``)
up to t = 0.2. Fixed h = h_factor x the right (coarser) spacing: both sides have neighbours.
"""
import numpy as np

from sphsim.analysis.exact import adiabatic_index
from sphsim.engine.particles import new_particles
from sphsim.errors import ConfigError
from sphsim.scene.resolution import with_smoothing
from sphsim.scene.toy_star import Derived, fixed_h_or

SECTIONS = ("shock_tube",)


def _spacings(tube):
    dx_left = tube.half_width / tube.n_left
    return dx_left, dx_left * tube.rho_left / tube.rho_right   # equal particle masses


COUNT_KEY = "shock_tube.n_left"


def particle_count(scene):
    """How many particles the tube holds (checked against memory before any is allocated)."""
    tube = scene.shock_tube
    dx_left, dx_right = _spacings(tube)
    return tube.n_left + int(tube.half_width / dx_right) + 1


def mean_spacing(scene):
    """The right (coarser) spacing, the length the h rule scales."""
    return _spacings(scene.shock_tube)[1]


def derive(scene):
    tube = scene.shock_tube
    if scene.dim != 1:
        raise ConfigError("dim: the shock tube is 1D (got dim = %d)" % scene.dim)
    dx_left, dx_right = _spacings(tube)
    h = fixed_h_or(scene, lambda: tube.h_factor * scene.kernel.h_factor * dx_right)
    extra = {"shock_tube.particle_mass": tube.rho_left * dx_left, "shock_tube.dx_left": dx_left,
             "shock_tube.dx_right": dx_right}
    return with_smoothing(scene, Derived(lam=0.0, h=h, mass=0.0, radius=0.0, extra=extra))


def initial_state(scene, derived, relax):
    tube = scene.shock_tube
    dx_left, dx_right = _spacings(tube)
    left = -np.arange(0.5, tube.n_left) * dx_left
    right = np.arange(0.5, tube.half_width / dx_right) * dx_right
    x = np.zeros((3, left.size + right.size))
    x[0] = np.concatenate([left[::-1], right])
    gamma = adiabatic_index(scene.eos.gamma, scene.eos.n)
    u = np.where(x[0] < 0, tube.p_left / ((gamma - 1) * tube.rho_left),
                 tube.p_right / ((gamma - 1) * tube.rho_right))
    m = np.full(x.shape[1], tube.rho_left * dx_left)
    return new_particles(x, np.zeros_like(x), m, derived.h, u=u), {}
