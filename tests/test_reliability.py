"""Never lose data: stops on non-finite values, signals, SIGKILL and --resume, damaged inputs."""
import signal

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from sphsim.cli import main
from sphsim.run.simulation import Simulation, SimulationError
from sphsim.scene.config import load_scene

from conftest import CONFIGS
from helpers import cli, wait_for

COLLAPSE = str(CONFIGS / "collapse.yaml")
# 1600 steps of N = 400: long enough to be killed part way, ~2 s on 2 cores once compiled.
LONG = ["--set", "particles.n=400", "--set", "time.t_end=64", "--set", "output.every=0.5", "--no-plot"]


def assert_same_snapshot(a, b):
    with h5py.File(a) as fa, h5py.File(b) as fb:
        assert fa["Header"].attrs["Time"] == fb["Header"].attrs["Time"]
        for name in fa["PartType0"]:
            assert np.array_equal(fa["PartType0"][name][()], fb["PartType0"][name][()]), name


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("full") / "run"
    proc = cli("run", COLLAPSE, *LONG, "-o", out)
    assert proc.wait() == 0, proc.stderr.read()
    return out


def test_sigkill_at_any_point_then_resume_is_bitwise_identical(uninterrupted, tmp_path):
    out = tmp_path / "run"
    for kill_after in ("snapshot_0020.h5", "snapshot_0080.h5"):   # twice, at different points
        args = ("run", COLLAPSE, *LONG, "-o", out) if kill_after.endswith("20.h5") else \
            ("run", COLLAPSE, *LONG, "--resume", out)
        proc = cli(*args)
        wait_for(out / kill_after)
        proc.send_signal(signal.SIGKILL)
        assert proc.wait() == -signal.SIGKILL
    proc = cli("run", COLLAPSE, *LONG, "--resume", out)
    assert proc.wait() == 0, proc.stderr.read()
    assert_same_snapshot(out / "snapshot_0128.h5", uninterrupted / "snapshot_0128.h5")
    assert (out / "diagnostics.csv").read_bytes() == (uninterrupted / "diagnostics.csv").read_bytes()
    assert not list(out.glob(".*tmp*")), "temporary files left behind"


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_signal_finishes_the_step_saves_and_says_how_to_resume(uninterrupted, tmp_path, signum):
    out = tmp_path / "run"
    proc = cli("run", COLLAPSE, *LONG, "-o", out)
    wait_for(out / "snapshot_0010.h5")
    proc.send_signal(signum)
    assert proc.wait() == 130
    message = proc.stderr.read().strip().splitlines()[-1]
    assert "interrupted at step" in message and f"--resume {out}" in message
    assert (out / "restart.h5").is_file()
    resumed = cli("run", COLLAPSE, *LONG, "--resume", out)
    assert resumed.wait() == 0, resumed.stderr.read()
    assert_same_snapshot(out / "snapshot_0128.h5", uninterrupted / "snapshot_0128.h5")
    assert not (out / "restart.h5").exists()


def test_resume_of_a_complete_run_changes_nothing(uninterrupted):
    before = (uninterrupted / "snapshot_0128.h5").read_bytes()
    result = CliRunner().invoke(main, ["run", COLLAPSE, *LONG, "--resume", str(uninterrupted)])
    assert result.exit_code == 0 and "already complete" in result.output
    assert (uninterrupted / "snapshot_0128.h5").read_bytes() == before


def test_resume_refuses_a_different_scene_or_a_damaged_snapshot(uninterrupted, tmp_path):
    different = CliRunner().invoke(main, ["run", COLLAPSE, *LONG, "--set", "eos.k=0.2",
                                          "--resume", str(uninterrupted)])
    assert different.exit_code == 2 and "eos.k is 0.2 here but 0.1" in different.output
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    for name in ("snapshot_0000.h5", "snapshot_0001.h5"):
        (damaged / name).write_bytes((uninterrupted / name).read_bytes())
    for name in ("snapshot_0000.h5", "snapshot_0001.h5"):   # one damaged falls back (issue 14): both
        (damaged / name).write_bytes((damaged / name).read_bytes()[:5000])
    result = CliRunner().invoke(main, ["run", COLLAPSE, *LONG, "--resume", str(damaged)])
    assert result.exit_code == 2 and "snapshot_0001.h5" in result.output
    assert "no older snapshot is intact" in result.output
    assert len(result.output.strip().splitlines()) == 1
    empty = CliRunner().invoke(main, ["run", COLLAPSE, "--resume", str(tmp_path / "none")])
    assert empty.exit_code == 2 and "holds no run" in empty.output


def test_non_finite_state_stops_at_once_and_keeps_the_last_good_snapshot(tmp_path):
    sim = Simulation(load_scene(COLLAPSE, ["particles.n=100", "time.t_end=2", "output.every=0.5"]))
    poisoned = {"done": False}

    def poison(s):   # a blow-up in the velocity of one particle just after t = 0.5
        if s.time > 0.5 and not poisoned["done"]:
            s.state.v[1, np.flatnonzero(s.state.ids == 17)[0]] = np.nan
            poisoned["done"] = True

    with pytest.raises(SimulationError) as err:
        sim.run(tmp_path, on_step=poison)
    message = str(err.value)
    # Poisoned after the step that reached t = 0.56; the next step (to 0.58) stops the run.
    assert f"non-finite position at step {sim.step}, t = 0.58, particle ID 17" == message
    assert sorted(p.name for p in tmp_path.glob("snapshot_*.h5")) == ["snapshot_0000.h5", "snapshot_0001.h5"]
    failed = tmp_path / f"failed_step_{sim.step:06d}.h5"
    with h5py.File(failed) as f:
        assert not np.isfinite(f["PartType0/Velocities"][()]).all()
    rows = (tmp_path / "diagnostics.csv").read_text().splitlines()
    assert len(rows) == 1 + sim.step   # header, initial row, every completed step


def test_a_blow_up_from_the_command_line_is_one_clear_line(tmp_path):
    # M = 1e150 makes the first step fling particles 1e147 cell sizes apart.
    result = CliRunner().invoke(main, ["run", COLLAPSE, "--set", "star.mass=1e150", "-o", str(tmp_path / "out")])
    assert result.exit_code == 1
    line = result.output.strip().splitlines()[-1]
    assert "at step 1, t = 0.04" in line and "failed_step_000001.h5" in line and "last good snapshot" in line
    assert (tmp_path / "out" / "snapshot_0000.h5").is_file()


def test_an_overflowing_initial_state_is_refused_before_anything_is_written(tmp_path):
    result = CliRunner().invoke(main, ["run", COLLAPSE, "--set", "star.mass=1e300", "-o", str(tmp_path / "out")])
    assert result.exit_code == 2 and "initial state: non-finite" in result.output
    assert not (tmp_path / "out").exists()


def test_output_folder_that_cannot_be_a_folder_is_reported_before_the_run(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = CliRunner().invoke(main, ["run", COLLAPSE, "-o", str(blocker / "sub")])
    assert result.exit_code == 2 and "cannot write" in result.output
