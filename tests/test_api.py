"""The Python API (sphsim/__init__.py): what a notebook user holds, checked against the CLI,
the snapshot files themselves and the exact star."""
import os
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

import sphsim
from sphsim.analysis import exact as analytic
from sphsim.cli import main

from conftest import CONFIGS

ROOT = CONFIGS.parent
SHORT = {"particles.n": 60, "time.t_end": 1.0, "output.every": 0.25}


def python(code, cwd, **env):
    """Run `code` in a fresh interpreter (its own numba state) in `cwd`."""
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True,
                          env={**os.environ, "OMP_WAIT_POLICY": "passive", **env}, timeout=300)


def run_files(folder):
    return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())
            if p.name.startswith("snapshot_") or p.name == "diagnostics.csv"}


def test_python_run_equals_sphsim_run_bitwise(tmp_path, short_run):
    """`import sphsim; sphsim.Simulation(sphsim.load_scene("collapse")).run(dir)` against
    `sphsim run configs/collapse.yaml`, every snapshot and diagnostics.csv byte for byte. Both
    processes load numba's cached machine code, which short_run (the collapse's scheme, in this
    process) has written if the cache was cold: code compiled in memory may differ from the
    cached in the last bit (README, "Bitwise means the same machine code")."""
    for name in ("api", "cli"):
        (tmp_path / name).mkdir()
    code = "import sphsim; sphsim.Simulation(sphsim.load_scene('collapse')).run('output/collapse')"
    done = python(code, tmp_path / "api")
    assert done.returncode == 0, done.stderr
    cli = subprocess.run([sys.executable, "-m", "sphsim.cli", "run", str(CONFIGS / "collapse.yaml"), "--no-plot"],
                         cwd=tmp_path / "cli", capture_output=True, text=True, timeout=300,
                         env={**os.environ, "OMP_WAIT_POLICY": "passive"})
    assert cli.returncode == 0, cli.stderr
    api, ours = run_files(tmp_path / "api" / "output/collapse"), run_files(tmp_path / "cli" / "output/collapse")
    assert len(api) == 22 and api.keys() == ours.keys()
    for name in api:
        assert api[name] == ours[name], name


def test_import_and_plotting_leave_the_backend_alone(tmp_path, short_run):
    """Importing every drawing module and drawing every kind of figure keeps the backend a user
    chose; the library never even imports pyplot."""
    _, summary = short_run
    snaps = [str(p) for p in summary["snapshots"]]
    code = f"""
import sys, matplotlib
matplotlib.use("svg")
import sphsim, sphsim.viz.plotting, sphsim.viz.movie, sphsim.verify.cases, sphsim.sweep.plot, sphsim.cli
fig = sphsim.plot_snapshot({snaps[-1]!r})
sphsim.viz.plotting.draw_snapshot(sphsim.read_snapshot({snaps[-1]!r}), "final.png")
sphsim.make_movie({str(Path(snaps[0]).parent)!r}, "movie.gif")
sphsim.verify.cases.time_series_figure("series.png", [0, 1], [0, 1], [0, 1], "a", "b", "y", "t")
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules, type(fig).__mro__[1].__name__)
"""
    done = python(code, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["svg", "False", "Figure"]
    assert (tmp_path / "final.png").read_bytes()[:4] == b"\x89PNG"


def test_load_scene_by_name_path_dict_or_list():
    by_name = sphsim.load_scene("collapse", {"particles.n": 200, "time.dt": "auto"})
    by_path = sphsim.load_scene(CONFIGS / "collapse.yaml", ["particles.n=200", "time.dt=auto"])
    assert by_name == by_path and by_name.particles.n == 200 and by_name.time.dt == "auto"
    with pytest.raises(sphsim.ConfigError, match=r"^kernel\.kind: unknown name 'cubic'; did you mean 'cubic_spline'\?"):
        sphsim.load_scene("collapse", {"kernel.kind": "cubic"})
    with pytest.raises(sphsim.SphsimError, match="no such config file .*collapse, collapse_1200"):
        sphsim.load_scene("nosuchscene")


def test_errors_share_one_base_class():
    for error in (sphsim.ConfigError, sphsim.SnapshotError, sphsim.SimulationError, sphsim.RunInterrupted,
                  sphsim.OutputError, sphsim.ResumeError):
        assert issubclass(error, sphsim.SphsimError)
    assert issubclass(sphsim.ConfigError, ValueError) and issubclass(sphsim.SimulationError, RuntimeError)


def test_derive_needs_no_simulation():
    d = sphsim.derive(sphsim.load_scene("collapse"))
    assert d.lam == pytest.approx(analytic.toy_star_lambda(2.0, 0.75, 0.1, 1.0, 2), rel=1e-14)
    assert d.radius == pytest.approx(0.75, rel=1e-12)


def test_step_advance_to_and_particles_in_id_order():
    sim = sphsim.Simulation(sphsim.load_scene("collapse", SHORT))
    assert sim.step == 0 and sim.step() == pytest.approx(0.04) and sim.step == 1
    assert sim.advance_to(0.6) == 0.6 and sim.time == 0.6   # 0.5 + 2 dt, then a step cut to 0.6
    sim.step()
    assert sim.time == 0.5 + 3 * 0.04                         # the fixed-dt times go on as before
    p = sim.particles()
    S = sim.state
    assert not np.array_equal(S.ids, np.arange(1, 61)), "the engine's order should differ from ID order here"
    assert list(p["ParticleIDs"]) == list(range(1, 61))   # from 1, as GADGET
    for i in (0, 17, 59):
        k = np.flatnonzero(S.ids == i + 1)[0]
        assert np.array_equal(p["Coordinates"][i], S.x[:, k]) and p["Density"][i] == S.rho[k]
    p["Coordinates"][:] = 0.0
    assert np.abs(sim.state.x).max() > 0                    # a copy: the state is untouched
    sim.advance_to(5.0)
    assert sim.finished and sim.time == 1.0


def test_read_snapshot_is_a_mapping_in_id_order(short_run):
    _, summary = short_run
    path = summary["snapshots"][-1]
    snap = sphsim.read_snapshot(path)
    with h5py.File(path) as f:
        stored = {name: f["PartType0"][name][()] for name in f["PartType0"]}
        assert snap.header["NumPart_Total"][0] == snap.n and snap.time == f["Header"].attrs["Time"]
    order = np.argsort(stored["ParticleIDs"])
    assert set(snap) == set(stored)
    for name, values in stored.items():
        assert np.array_equal(snap[name], values[order]), name
    assert snap.parameters["scene"] == "toy_star" and snap.parameters["particles.n"] == 200


def test_read_diagnostics_columns(short_run):
    sim, summary = short_run
    d = sphsim.read_diagnostics(summary["diagnostics"].parent)
    assert d["step"].dtype == np.int64 and list(d["step"]) == list(range(sim.step + 1))
    assert d["time"][-1] == 2.0 and d["total_energy"].dtype == np.float64
    assert set(d) == set(sphsim.run.simulation.DIAGNOSTICS)


def test_run_refuses_a_folder_holding_a_run(tmp_path):
    scene = sphsim.load_scene("collapse", SHORT)
    sphsim.Simulation(scene).run(tmp_path)
    with pytest.raises(sphsim.OutputError, match="already holds a run"):
        sphsim.Simulation(scene).run(tmp_path)
    (tmp_path / "snapshot_0009.h5").write_bytes(b"left over")
    sphsim.Simulation(scene).run(tmp_path, overwrite=True)
    assert sorted(p.name for p in tmp_path.glob("snapshot_*")) == [f"snapshot_{i:04d}.h5" for i in range(5)]


def test_resume_from_python_is_bitwise_the_uninterrupted_run(tmp_path):
    """Stopped once by a signal (restart.h5) and once killed (rows past the last snapshot, half
    a row, later snapshots gone): Simulation.resume(folder).run() ends byte for byte as the run
    that never stopped, diagnostics.csv included (its rows end in CRLF)."""
    scene = sphsim.load_scene("collapse", {"particles.n": 60, "time.t_end": 3.0, "output.every": 0.5})
    sphsim.Simulation(scene).run(tmp_path / "full")
    out = tmp_path / "run"
    with pytest.raises(sphsim.RunInterrupted):
        sphsim.Simulation(scene).run(out, stop=lambda: True)
    assert (out / "restart.h5").is_file()
    resumed = sphsim.Simulation.resume(out)
    assert resumed.step == 1 and resumed.scene == replace(scene, output=resumed.scene.output)
    with pytest.raises(sphsim.RunInterrupted):
        resumed.run(stop=lambda: resumed.time > 1.7)
    for late in ("snapshot_0004.h5", "restart.h5"):   # as if killed after snapshot 3 (t = 1.5)
        (out / late).unlink(missing_ok=True)
    with open(out / "diagnostics.csv", "ab") as f:
        f.write(b"99999,1.0,0.0")                      # half a row
    summary = sphsim.Simulation.resume(out).run()
    # dt = 0.04 takes 13 steps per output interval of 0.5 (the last one shortened): snapshot 3
    # is step 39 of 78.
    assert summary["resumed_at"] == 39 and summary["steps"] == 78 - 39
    assert [p.name for p in summary["snapshots"]] == [f"snapshot_{i:04d}.h5" for i in range(7)]
    full, ours = run_files(tmp_path / "full"), run_files(out)
    assert full.keys() == ours.keys()
    for name in full:   # the stored output.dir differs, so compare the data, not the files
        if name.endswith(".csv"):
            assert ours[name] == full[name]
        else:
            with h5py.File(out / name) as a, h5py.File(tmp_path / "full" / name) as b:
                for dataset in a["PartType0"]:
                    assert np.array_equal(a["PartType0"][dataset][()], b["PartType0"][dataset][()])
    assert sphsim.Simulation.resume(out).finished


def test_resume_with_another_scene_names_the_key(tmp_path):
    sphsim.Simulation(sphsim.load_scene("collapse", SHORT)).run(tmp_path)
    with pytest.raises(sphsim.ResumeError, match=r"^eos\.k is 0\.2 here but 0\.1 in the run in"):
        sphsim.Simulation.resume(tmp_path, sphsim.load_scene("collapse", {**SHORT, "eos.k": 0.2}))
    with pytest.raises(sphsim.ResumeError, match="holds no run"):
        sphsim.Simulation.resume(tmp_path / "none")


def test_resumed_run_reports_its_own_steps_and_every_snapshot(tmp_path):
    """The summary of `sphsim run --resume`: the steps this run took (not the whole run's), all
    the run's snapshots, and where it resumed."""
    sets = ["--set", "particles.n=60", "--set", "time.t_end=2", "--set", "output.every=0.5", "--no-plot"]
    out = tmp_path / "run"
    assert CliRunner().invoke(main, ["run", str(CONFIGS / "collapse.yaml"), *sets, "-o", str(out)]).exit_code == 0
    for late in ("snapshot_0003.h5", "snapshot_0004.h5"):
        (out / late).unlink()
    result = CliRunner().invoke(main, ["run", str(CONFIGS / "collapse.yaml"), *sets, "--resume", str(out)])
    assert result.exit_code == 0, result.output
    first = result.output.splitlines()[0]
    # 13 steps per output interval (dt = 0.04, every 0.5): resumed at snapshot 2, step 26 of 52.
    assert re.match(r"26 steps in [0-9.]+ s \([0-9]+ steps/s\), N = 60, 2D, resumed at step 26$", first), first
    assert f"snapshots:   5 files, {out}/snapshot_0000.h5 ... snapshot_0004.h5" in result.output


def test_readme_python_api_runs_as_written(tmp_path):
    """The README's "Python API" code block, exactly as printed, in a fresh interpreter."""
    readme = (ROOT / "README.md").read_text()
    section = readme.split("\n## Python API\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert blocks, "no python block in the README's Python API section"
    done = python("\n".join(blocks), tmp_path, MPLBACKEND="Agg")
    assert done.returncode == 0, done.stderr
    assert "relative L1 error" in done.stdout and (tmp_path / "output/api/snapshot_0010.h5").is_file()


@pytest.mark.parametrize("config", sorted(p.stem for p in CONFIGS.glob("*.yaml")))
@pytest.mark.parametrize("extra", [{}, {"effects": ["pressure", "toy_gravity", "variable_h"], "kernel.h": 0.05}])
def test_the_stored_parameters_give_back_the_scene(config, extra):
    """Simulation.resume(folder) rebuilds the scene from a snapshot's /Parameters: every shipped
    scene, with 'auto' rules and variable_h's resolved keys, comes back as the same run."""
    from sphsim.scene.load import scene_from_parameters
    from sphsim.scene.load import resolved_parameters

    if extra and config in ("collide", "sod", "polytrope", "evrard", "collide_self_gravity"):
        extra = {"kernel.h": 0.05}
    scene = sphsim.load_scene(config, extra)
    stored = resolved_parameters(scene)
    again = scene_from_parameters(stored)
    assert resolved_parameters(again) == stored
    assert again.toy_gravity.lam == scene.toy_gravity.lam and again.kernel.h == scene.kernel.h
