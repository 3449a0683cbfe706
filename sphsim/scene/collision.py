"""Two toy stars on a collision course (the lecture's Simulation 2).

Each star is first relaxed on its own (a damped toy-star collapse under the lambda that holds its
mass M_i at its radius R_i), or read from a snapshot of an earlier relaxation (`starN.relaxed`).
The stars are then placed with the centre of mass of the pair at the origin, `separation` apart
along x and `impact_parameter` apart along y, approaching each other at `speed`, with zero total
momentum.

During the collision every particle feels the mutual toy gravity towards the system's centre of
mass with one lambda: by default (toy_gravity.lambda: auto) the one that holds star 1 at R1, so
the primary stays in equilibrium in the field it feels; star 2, relaxed under its own lambda,
adjusts to it on the way in. The merged star's exact profile is that of mass M1 + M2 under this
lambda.
"""
import math

import numpy as np

from sphsim.analysis.exact import checked_lambda, toy_star_radius
from sphsim.analysis.measures import centre_of_mass
from sphsim.errors import ConfigError
from sphsim.scene.schema import AUTO
from sphsim.io.names import RELAXED_FILES  # noqa: F401 (re-exported: the name scripts know)
from sphsim.engine.particles import new_particles
from sphsim.scene import toy_star
from sphsim.scene.resolution import UNIT_BALL_VOLUME, with_smoothing
from sphsim.scene.toy_star import Derived, auto_smoothing_length, blamed_key, fixed_h_or

SECTIONS = ("star1", "star2", "collision")


COUNT_KEY = "star1.n"


def particle_count(scene):
    """How many particles the scene makes (checked against memory before any is allocated)."""
    return scene.star1.n + scene.star2.n


def mean_spacing(scene):
    """(V/N)^(1/d) at star 1's radius with N = N1 + N2, the length the h rule scales."""
    s1, s2, d = scene.star1, scene.star2, scene.dim
    return s1.radius * (UNIT_BALL_VOLUME[d - 1] / (s1.n + s2.n)) ** (1.0 / d)


def self_gravitating(scene):
    return "self_gravity" in scene.effects


def derive(scene):
    if self_gravitating(scene):
        return _derive_self_gravitating(scene)
    s1, s2, eos, d = scene.star1, scene.star2, scene.eos, scene.dim
    lam = scene.toy_gravity.lam
    if lam == AUTO:
        lam = checked_lambda(s1.mass, s1.radius, eos.k, eos.n, d, blamed_key(scene, "star1"))
    # The lecture: h = 0.04/sqrt(N/1000) with N = N1 + N2 (the toy-star rule at R = R1).
    h = fixed_h_or(scene, lambda: scene.kernel.h_factor * auto_smoothing_length(
        s1.radius, s1.n + s2.n, d, scene.kernel.kind))
    mass = s1.mass + s2.mass
    extra = {f"{name}.{key}": value
             for name, spec in (("star1", s1), ("star2", s2))
             for key, value in (("particle_mass", spec.mass / spec.n),
                                ("relax_lambda", checked_lambda(spec.mass, spec.radius, eos.k, eos.n, d,
                                                                blamed_key(scene, name))))}
    return with_smoothing(scene, Derived(lam=float(lam), h=float(h), mass=mass,
                                         radius=toy_star_radius(mass, lam, eos.k, eos.n, d), extra=extra))


def _derive_self_gravitating(scene):
    from sphsim.analysis.self_gravity import polytrope_radius

    s1, s2 = scene.star1, scene.star2
    if scene.eos.n != 1.0:
        raise ConfigError(f"eos.n: stars under self_gravity are n = 1 polytropes (got {scene.eos.n:g})")
    h = fixed_h_or(scene, lambda: scene.kernel.h_factor * auto_smoothing_length(
        s1.radius, s1.n + s2.n, 3, scene.kernel.kind))
    radius = polytrope_radius(scene.eos.k, scene.gravity.G)
    extra = {f"{name}.particle_mass": spec.mass / spec.n for name, spec in (("star1", s1), ("star2", s2))}
    return with_smoothing(scene, Derived(lam=0.0, h=float(h), mass=s1.mass + s2.mass, radius=radius,
                                         extra={**extra, "exact.radius": radius}))


def relaxation_scene(scene, spec, h):
    """The damped single-star scene that relaxes one star of the collision."""
    c = scene.collision
    if self_gravitating(scene):
        return _polytrope_relaxation(scene, spec, h)
    return toy_star.relaxation_scene(scene, derive(scene), spec.n, spec.seed, spec.mass, spec.radius,
                                     h, c.relax_nu, c.relax_time, cfl=scene.time.cfl)


def _polytrope_relaxation(scene, spec, h):
    """An n = 1 polytrope of spec's particles, mass and (start) radius, relaxed with damping
    under the collision's gravity section."""
    from dataclasses import asdict

    from sphsim.engine.physics import smoothing_sections
    from sphsim.scene.config import scene_from_dict

    c = scene.collision
    smoothing_effects, smoothing = smoothing_sections(scene, derive(scene))
    return scene_from_dict({
        "scene": "polytrope", "dim": 3, "effects": ["pressure", "self_gravity", "damping"] + smoothing_effects,
        "particles": {"n": spec.n}, "star": {"mass": spec.mass, "radius": spec.radius},
        "eos": {"kind": "polytropic", "k": scene.eos.k, "n": 1.0}, "gravity": asdict(scene.gravity),
        "damping": {"nu": c.relax_nu}, "kernel": {"kind": scene.kernel.kind, "h": h},
        "time": {"t_end": c.relax_time, "dt": "auto", "cfl": scene.time.cfl},
        "output": {"every": c.relax_time}, **smoothing})


def relaxed_star(scene, name, h, relax):
    """(state, parameters) of star `name` relaxed now (by `relax`, which sphsim.run hands in), or
    read from its `relaxed` snapshot."""
    spec = getattr(scene, name)
    relaxation = relaxation_scene(scene, spec, h)
    if spec.relaxed:
        return _read_relaxed(f"{name}.relaxed", spec.relaxed, relaxation)
    return relax(relaxation)


# Keys a relaxed snapshot must share with the star it stands in for.
_MATCH = ("dim", "particles.n", "star.mass", "star.radius", "eos.k", "eos.n", "kernel.kind", "kernel.h")


def _read_relaxed(key, path, relax):
    from sphsim.io.checked import read_for_run
    from sphsim.io.snapshot import SnapshotError
    from sphsim.scene.load import resolved_parameters

    snap = toy_star.read_start(key, path)
    wanted = resolved_parameters(relax)
    for k in _MATCH:
        have, want = snap.parameters.get(k), wanted[k]
        same = math.isclose(have, want, rel_tol=1e-12) if isinstance(want, float) and \
            isinstance(have, (int, float)) else have == want
        if not same:
            raise ConfigError(f"{key}: {path} has {k} = {have}, this star needs {want}")
    d = snap.data
    S = new_particles(d["x"], d["v"], d["m"], d["h"], u=d["u"])
    return S, snap.parameters


def place(S, offset, velocity, first_id):
    """The star S moved to rest at `offset` (its own centre of mass), then given `velocity`."""
    centre = centre_of_mass(S.m, S.x)
    x = S.x - centre[:, None] + np.asarray(offset)[:, None]
    v = np.zeros_like(S.v) + np.asarray(velocity)[:, None]
    return x, v, S.m, S.u, first_id + np.arange(S.m.size)


def initial_state(scene, derived, relax):
    c, d = scene.collision, scene.dim
    if d == 1 and c.impact_parameter != 0.0:
        raise ConfigError("collision.impact_parameter: must be 0 in 1D")
    (S1, p1), (S2, p2) = (relaxed_star(scene, name, derived.h, relax) for name in ("star1", "star2"))
    M1, M2 = S1.m.sum(), S2.m.sum()
    f1, f2 = M2 / (M1 + M2), M1 / (M1 + M2)   # lever arms that keep the centre of mass at 0
    parts = [place(S1, (-c.separation * f1, -c.impact_parameter * f1, 0.0), (c.speed * f1, 0, 0), 1),
             place(S2, (c.separation * f2, c.impact_parameter * f2, 0.0), (-c.speed * f2, 0, 0), 1 + S1.m.size)]
    x, v, m, u, ids = (np.concatenate(arrays, axis=-1) for arrays in zip(*parts))
    S = new_particles(x, v, m, derived.h, u=u, ids=ids)
    return S, dict(zip(RELAXED_FILES, ((S1, p1), (S2, p2))))
