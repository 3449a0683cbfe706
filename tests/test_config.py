"""Scene config: overrides, coercion, derived values (lambda, h) against the reference formulas."""
import math

import pytest

from sphsim.analysis.exact import toy_star_lambda, toy_star_radius
from sphsim.scene.config import (ConfigError, apply_overrides, dotted_keys, flatten, foreign_sections,
                           load_scene, scene_from_dict)
from sphsim.scene.toy_star import auto_smoothing_length, derive

from conftest import CONFIGS

# Each documented key with a value unlike its default, and where the scene must show it.
PUBLIC_KEYS = {"dim": 3, "particles.n": 123, "particles.seed": 7, "star.mass": 3.5, "star.radius": 0.6,
               "eos.k": 0.25, "eos.n": 1.5, "damping.nu": 0.4, "kernel.kind": "cubic_spline",
               "kernel.h": 0.07, "time.t_end": 3.0, "time.dt": "auto", "output.dir": "somewhere/else",
               "output.every": 0.25, "effects": ["pressure", "toy_gravity"]}


def test_public_dotted_keys_set_what_they_name():
    default = flatten(scene_from_dict({}))
    assert set(PUBLIC_KEYS) <= set(dotted_keys())
    for key, value in PUBLIC_KEYS.items():
        assert default[key] != value, key
        scene = scene_from_dict(apply_overrides({}, [f"{key}={value}"]))
        changed = {k for k, v in flatten(scene).items() if v != default[k]}
        assert changed == {key} and flatten(scene)[key] == value, key


@pytest.mark.parametrize("dim, expected", [(1, 1.4222222222), (2, 1.6096262887), (3, 2.0120328608)])
def test_lambda_matches_the_reference_table(dim, expected):
    # ../shared/reference/physics.md: M = 2, R = 0.75, k = 0.1, n = 1.
    assert toy_star_lambda(2.0, 0.75, 0.1, 1.0, dim) == pytest.approx(expected, abs=1e-10)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("n", [0.5, 1.0, 1.5, 3.0])
def test_equilibrium_radius_inverts_lambda(dim, n):
    lam = toy_star_lambda(3.0, 0.6, 0.2, n, dim)
    assert toy_star_radius(3.0, lam, 0.2, n, dim) == pytest.approx(0.6, rel=1e-13)


def test_collapse_config_is_the_lecture_table():
    sc = load_scene(CONFIGS / "collapse.yaml")
    assert (sc.particles.n, sc.dim, sc.time.t_end, sc.time.dt) == (100, 2, 20.0, 0.04)
    assert (sc.star.mass, sc.star.radius, sc.eos.k, sc.eos.n, sc.damping.nu) == (2, 0.75, 0.1, 1, 1)
    assert sc.kernel.kind == "truncated_gaussian"
    assert derive(sc).h == pytest.approx(0.04 / math.sqrt(100 / 1000), rel=1e-14)
    assert load_scene(CONFIGS / "collapse_1200.yaml").particles.n == 1200


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_auto_h_keeps_the_neighbour_count_fixed(dim):
    # Expected neighbours within 2h in a uniform star: N (2h/R)^d, the same for every N.
    counts = [n * (2 * auto_smoothing_length(0.75, n, dim) / 0.75) ** dim for n in (100, 1000, 10**5)]
    assert counts == pytest.approx([1000 * (0.08 / 0.75) ** 2] * 3, rel=1e-12)


def test_overrides_parse_values_as_yaml_and_nest():
    data = apply_overrides({}, ["particles.n=2000", "time.t_end=5", "effects=[pressure]",
                                "kernel.h=auto", "toy_gravity.lambda=2.5"])
    sc = scene_from_dict(data)
    assert sc.particles.n == 2000 and sc.time.t_end == 5.0 and sc.effects == ("pressure",)
    assert sc.toy_gravity.lam == 2.5 and derive(sc).lam == 2.5


def test_flatten_round_trips_through_the_schema():
    sc = scene_from_dict({"dim": 3, "kernel": {"kind": "lucy", "h": 0.2}})
    flat = flatten(sc, skip=foreign_sections(sc))
    nested = {}
    for key, value in flat.items():
        node = nested
        *parents, leaf = key.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    assert scene_from_dict(nested) == sc


@pytest.mark.parametrize("data, key", [
    ({"time": {"dt": True}}, "time.dt"),
    ({"effects": ["pressure", "pressure"]}, "effects"),
    ({"output": {"every": 0}}, "output.every"),
    ({"damping": {"nu": -1}}, "damping.nu"),
    ({"nu": 1}, "nu"),
])
def test_invalid_values_name_their_key(data, key):
    with pytest.raises(ConfigError, match=f"^{key}"):
        scene_from_dict(data)
