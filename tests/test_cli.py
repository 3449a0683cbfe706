"""The command line through click's CliRunner: run, plot, info, and every kind of bad input."""
import csv

import numpy as np
import pytest
from click.testing import CliRunner

from sphsim.cli import main
from sphsim.io import snapshot as io
from sphsim.run.simulation import DIAGNOSTICS

from conftest import CONFIGS

COLLAPSE = str(CONFIGS / "collapse.yaml")
SHORT = ["--set", "particles.n=100", "--set", "time.t_end=1", "--set", "output.every=0.5"]


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "collapse"
    result = invoke("run", COLLAPSE, *SHORT, "--output", out)
    return result, out


def test_run_writes_snapshots_diagnostics_and_figure(cli_run):
    result, out = cli_run
    assert result.exit_code == 0, result.output
    snaps = sorted(out.glob("snapshot_*.h5"))
    assert [p.name for p in snaps] == ["snapshot_0000.h5", "snapshot_0001.h5", "snapshot_0002.h5"]
    assert (out / "final.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for path in (snaps[0], out / "diagnostics.csv", out / "final.png"):
        assert str(path.name) in result.output
    assert "relative L1 error" in result.output


def test_diagnostics_has_one_row_per_step_consistent_with_snapshots(cli_run):
    _, out = cli_run
    rows = list(csv.DictReader((out / "diagnostics.csv").open()))
    assert list(rows[0]) == DIAGNOSTICS
    # Two 0.5 intervals of 12 steps of 0.04 and one of 0.02 (snapshots land on output times).
    assert [int(r["step"]) for r in rows] == list(range(27))
    np.testing.assert_allclose([float(r["time"]) for r in rows][12:15], [0.48, 0.5, 0.54])
    last = io.read_snapshot(out / "snapshot_0002.h5").data
    kinetic = 0.5 * np.sum(last["m"] * np.sum(last["v"] ** 2, axis=0))
    assert float(rows[-1]["kinetic_energy"]) == pytest.approx(kinetic, rel=1e-12)
    assert float(rows[-1]["max_density"]) == pytest.approx(last["rho"].max(), rel=1e-14)
    potential = 0.5 * 1.6096262886528476 * np.sum(last["m"] * np.sum(last["x"] ** 2, axis=0))
    assert float(rows[-1]["potential_energy"]) == pytest.approx(potential, rel=1e-9)
    # Damping only removes energy: dE/dt = -nu sum m v^2.
    energy = [float(r["total_energy"]) for r in rows]
    assert energy[-1] < energy[0]


def test_plot_draws_any_snapshot(cli_run, tmp_path):
    _, out = cli_run
    target = tmp_path / "first.png"
    result = invoke("plot", out / "snapshot_0000.h5", "-o", target)
    assert result.exit_code == 0, result.output
    assert target.read_bytes()[:4] == b"\x89PNG"


def test_info_prints_time_count_dimension_and_parameters(cli_run):
    _, out = cli_run
    result = invoke("info", out / "snapshot_0001.h5")
    assert result.exit_code == 0, result.output
    assert "time:       0.5\n" in result.output
    assert "particles:  100" in result.output and "dimension:  2" in result.output
    assert "toy_gravity.lambda = 1.6096262886" in result.output
    assert "particles.mass = 0.02" in result.output


def test_an_existing_run_is_not_overwritten_silently(cli_run):
    _, out = cli_run
    before = (out / "snapshot_0000.h5").read_bytes()
    refused = invoke("run", COLLAPSE, *SHORT, "--output", out)
    assert refused.exit_code == 2 and "--overwrite" in refused.output
    assert (out / "snapshot_0000.h5").read_bytes() == before


def test_overwrite_replaces_the_run(tmp_path):
    out = tmp_path / "run"
    assert invoke("run", COLLAPSE, *SHORT, "-o", out, "--no-plot").exit_code == 0
    result = invoke("run", COLLAPSE, "--set", "particles.n=50", "--set", "time.t_end=0.5",
                    "-o", out, "--overwrite", "--no-plot")
    assert result.exit_code == 0, result.output
    assert len(list(out.glob("snapshot_*.h5"))) == 2   # the old third snapshot is gone
    assert io.read_snapshot(out / "snapshot_0001.h5").n == 50


def assert_refused(result, *words):
    """Exit status 2, one line naming the problem, no traceback."""
    lines = result.output.strip().splitlines()
    assert result.exit_code == 2, result.output
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    assert "Traceback" not in result.output
    for word in words:
        assert word in lines[0], (word, lines[0])


BAD_SETS = [
    (["particles.nn=5"], ["particles.nn", "did you mean 'particles.n'"]),
    (["particles.n=abc"], ["particles.n", "expected an integer"]),
    (["particles.n=2.5"], ["particles.n", "integer"]),
    (["particles.n=0"], ["particles.n", ">= 1"]),
    (["star.mass=-1"], ["star.mass", "> 0"]),
    (["star.radius=0"], ["star.radius", "> 0"]),
    (["time.dt=0"], ["time.dt", "> 0"]),
    (["time.dt=-0.01"], ["time.dt"]),
    (["time.dt=yes"], ["time.dt", "a number"]),
    (["kernel.kind=cubic"], ["kernel.kind", "did you mean 'cubic_spline'"]),
    (["kernel.h=big"], ["kernel.h", "'auto'"]),
    (["effects=[pressure, viscosty]"], ["effects", "did you mean 'viscosity'"]),
    (["effects=[pressure, energy]"], ["effects", "ideal_gas"]),
    (["star1.n=5"], ["star1", "not used by scene 'toy_star'"]),
    (["time.dt=-1"], ["time.dt", "> 0"]),
    (["dim=4"], ["dim", "one of 1, 2, 3"]),
    (["eos.k=nan"], ["eos.k", "finite"]),
    (["particles.n"], ["--set", "KEY=VALUE"]),
    (["particles=3"], ["particles", "mapping"]),
    # found by the deep hypothesis campaign: a memory bomb and a newline in a path
    (["particles.n=16268435124"], ["particles.n", "GiB", "available"]),
    (["initial.from='a\nb.h5'"], ["initial.from", "no such snapshot file"]),
]


@pytest.mark.parametrize("overrides, words", BAD_SETS)
def test_bad_overrides_are_refused_and_nothing_is_written(tmp_path, overrides, words):
    out = tmp_path / "never"
    args = [a for o in overrides for a in ("--set", o)]
    assert_refused(invoke("run", COLLAPSE, *args, "-o", out), *words)
    assert not out.exists()


def test_missing_config_file(tmp_path):
    assert_refused(invoke("run", tmp_path / "nope.yaml"), "nope.yaml", "no such config file")
    assert_refused(invoke("run", "sub/nope.yaml"), "sub/nope.yaml", "no such config file")


@pytest.mark.parametrize("text, words", [
    ("partciles:\n  n: 10\n", ["partciles", "did you mean 'particles'"]),
    ("star:\n  mass: -2\n", ["star.mass", "> 0"]),
    ("dim: [2\n", ["not valid YAML"]),
    ("- 1\n- 2\n", ["mapping"]),
])
def test_bad_config_files(tmp_path, text, words):
    config = tmp_path / "scene.yaml"
    config.write_text(text)
    out = tmp_path / "out"
    assert_refused(invoke("run", config, "-o", out), *words)
    assert not out.exists()


def test_one_digit_exponents_from_yaml_are_numbers(tmp_path):
    # PyYAML reads 1e-2 as the string '1e-2'; the declared type decides.
    out = tmp_path / "out"
    result = invoke("run", COLLAPSE, "--set", "time.dt=4e-2", "--set", "time.t_end=8e-2",
                    "--set", "particles.n=20", "-o", out, "--no-plot")
    assert result.exit_code == 0, result.output
    assert io.read_snapshot(out / "snapshot_0001.h5").parameters["time.dt"] == 0.04


@pytest.mark.parametrize("command", ["plot", "info"])
def test_corrupt_or_missing_snapshot(cli_run, tmp_path, command):
    _, out = cli_run
    broken = tmp_path / "broken.h5"
    broken.write_bytes((out / "snapshot_0001.h5").read_bytes()[:2000])
    assert_refused(invoke(command, broken), "broken.h5")
    assert_refused(invoke(command, tmp_path / "absent.h5"), "absent.h5", "no such snapshot")
    assert not (tmp_path / "broken.png").exists()


def test_a_fixed_dt_far_above_the_courant_limit_is_reported_once(tmp_path):
    # 1D, N = 400: h = 0.011, so dt = 0.04 is ~9x 0.3 h/c (v_sig = c without flow).
    result = invoke("run", COLLAPSE, "--set", "dim=1", "--set", "particles.n=400",
                    "--set", "time.t_end=0.4", "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, result.output
    assert result.output.count("Warning: time.dt = 0.04 is") == 1
    assert "is 9.0x the Courant limit 0.3 h/v_sig = 0.0044" in result.output


def test_the_lecture_scene_runs_without_warnings(cli_run):
    result, _ = cli_run
    assert "Warning" not in result.output


def test_movie_of_a_run(cli_run, tmp_path):
    _, out = cli_run
    target = tmp_path / "run.gif"
    result = invoke("movie", out, "-o", target)
    assert result.exit_code == 0, result.output
    from PIL import Image

    assert Image.open(target).n_frames == 3


def test_movie_of_a_folder_without_snapshots(tmp_path):
    assert_refused(invoke("movie", tmp_path), "no snapshot_*.h5")


def test_run_falls_back_to_the_scenes_shipped_with_the_package(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)   # no configs/ folder here
    result = invoke("run", "collapse", "--set", "time.t_end=0.08", "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "out" / "snapshot_0001.h5").is_file()
    assert_refused(invoke("run", "colapse"), "colapse", "scenes shipped with sphsim", "collapse")
