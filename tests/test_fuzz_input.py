"""Property-based: any scene file or --set override either runs or is refused in one line."""
import os
import string
import tempfile
from pathlib import Path

import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from sphsim.cli import main
from sphsim.config import ConfigError, apply_overrides, dotted_keys, scene_from_dict

from conftest import CONFIGS

KEYS = [k for k in dotted_keys() if k != "scene"] + ["particles.nn", "stars", "kernel.kind.x", "time", "nu"]
SCALARS = st.one_of(
    st.integers(-5, 60), st.floats(allow_nan=True, allow_infinity=True), st.booleans(), st.none(),
    st.text(string.printable, max_size=8),
    st.sampled_from(["auto", "1e-3", "-1", "0", "cubic_spline", "lucy", "ideal_gas", "[pressure]",
                     "[pressure, energy]", "[damping, damping]", "1e400", "nan", ".inf"]),
)
def dump(value):
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


# Values as --set text: plausible raw YAML (mostly valid) or any dumped scalar, list or mapping.
PLAUSIBLE = st.sampled_from(["1", "2", "3", "0.5", "0.1", "1.3", "20", "auto", "cubic_spline", "wendland_c2",
                             "gaussian", "polytropic", "[pressure, toy_gravity, damping]",
                             "[pressure, viscosity]", "[toy_gravity]", "[]"])
ANY = st.one_of(SCALARS, st.lists(SCALARS, max_size=3),
                st.dictionaries(st.sampled_from(["n", "k", "x"]), SCALARS, max_size=2)).map(dump)
OVERRIDES = st.lists(st.tuples(st.sampled_from(KEYS), st.one_of(PLAUSIBLE, PLAUSIBLE, PLAUSIBLE, ANY)),
                     max_size=3)
CHEAP = ["time.t_end=0.08", "time.dt=0.04", "output.every=0.04", "initial.relax_time=0"]
# Deterministic by default, so CI never fails on an example it happened to draw today; a deep
# campaign: SPHSIM_FUZZ_EXAMPLES=2000 SPHSIM_FUZZ_RANDOM=1 python -m pytest tests/test_fuzz_input.py
FUZZ = settings(max_examples=int(os.environ.get("SPHSIM_FUZZ_EXAMPLES", "60")),
                derandomize="SPHSIM_FUZZ_RANDOM" not in os.environ, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@FUZZ
@given(OVERRIDES)
def test_any_override_gives_a_scene_or_an_error_naming_its_key(pairs):
    texts = [f"{k}={v}" for k, v in pairs]
    try:
        scene_from_dict(apply_overrides({}, texts))
    except ConfigError as err:
        first = str(err).split(":")[0]
        assert first in dotted_keys() or first.split(".")[0] in {k.split(".")[0] for k in KEYS} \
            or first.startswith("--set"), str(err)


def assert_ran_or_refused(result):
    event(f"exit {result.exit_code}")
    lines = result.output.strip().splitlines()
    assert "Traceback" not in result.output
    assert result.exit_code in (0, 1, 2), (result.exit_code, result.output, result.exception)
    if result.exit_code == 0:
        assert result.exception is None
    else:
        assert isinstance(result.exception, SystemExit), repr(result.exception)
        assert lines and lines[-1].startswith("Error: ")
        if result.exit_code == 2:
            assert len(lines) == 1, result.output


@FUZZ
@given(OVERRIDES)
def test_cli_overrides_run_or_are_refused(tmp_path, pairs):
    args = []
    for text in [f"{k}={v}" for k, v in pairs] + CHEAP:
        args += ["--set", text]
    out = Path(tempfile.mkdtemp(dir=tmp_path)) / "out"   # tmp_path is shared by all examples
    result = CliRunner().invoke(main, ["run", str(CONFIGS / "collapse.yaml"), *args, "-o", str(out),
                                       "--no-plot", "--overwrite"])
    assert_ran_or_refused(result)
    if result.exit_code == 2:
        assert not list(out.glob("snapshot_*.h5")) or "initial state" not in result.output


SECTIONS = st.dictionaries(st.sampled_from(["particles", "star", "eos", "kernel", "damping", "viscosity",
                                            "effects", "dim", "star1", "bogus"]),
                           st.one_of(SCALARS, st.dictionaries(st.sampled_from(["n", "k", "mass", "kind", "h",
                                                                               "radius", "nu", "alpha"]),
                                                              SCALARS, max_size=3)), max_size=4)


@FUZZ
@given(SECTIONS)
def test_scene_files_run_or_are_refused(tmp_path, data):
    config = tmp_path / "scene.yaml"
    config.write_text(yaml.safe_dump(data))
    args = [a for text in CHEAP for a in ("--set", text)]
    result = CliRunner().invoke(main, ["run", str(config), *args, "-o", str(tmp_path / "out"),
                                       "--no-plot", "--overwrite"])
    assert_ran_or_refused(result)
