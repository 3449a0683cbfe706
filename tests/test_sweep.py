"""sphsim sweep: the grid, the Dask runs against `sphsim run`, resuming, failures, dead workers."""
import csv
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from sphsim.cli import main
from sphsim.sweep import quantities
from sphsim.sweep import load_sweep, parse_sweep, points, run_sweep
from sphsim.sweep.table import ResultsTable

# Tiny 1D stars (N = 30, 40; a short relaxation, ~2 mode periods): a run takes ~0.2 s warm. The
# second block blows up at run time (lambda = 1e6 under a fixed dt 40x past its oscillation).
TINY = {
    "scene": "toystar_1d_modes",
    "set": {"initial.relax_time": 1.0, "time.t_end": 4.0, "output.every": 0.2},
    "vary": [{"particles.n": [30, 40]},
          {"particles.n": 30, "toy_gravity.lambda": 1.0e6, "time.dt": 0.04}],
    "repeats": 2,
    "record": ["final", "profile_error", "mode_frequency", "mode_frequency_error", "wall_s"],
    "plot": {"pareto": "profile_error"},
}


def write_sweep(folder, **changes):
    path = Path(folder) / "sweep.yaml"
    path.write_text(yaml.safe_dump({**TINY, **changes}, sort_keys=False))
    return path


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def rows_of(folder):
    with open(Path(folder) / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def same(recorded, value):
    """Bitwise equal through the table's text (NaN equals NaN)."""
    return float(recorded) == value or (math.isnan(float(recorded)) and math.isnan(value))


def run_alone(sweep, point, folder):
    """`sphsim run` of one point in a process of its own, as a user runs it."""
    sets = [a for s in point.overrides for a in ("--set", s)]
    cmd = [sys.executable, "-m", "sphsim.cli", "run", sweep.scene, *sets, "--output", str(folder),
           "--threads", "1", "--no-plot"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory):
    """The TINY sweep run once with `sphsim sweep` on a 2-worker local cluster.

    One point runs first in a process of its own, so that the sweep's workers and the runs it
    is compared with all load the same machine code from numba's cache: code numba has just
    compiled in memory can differ in the last bit from what it wrote to the cache (fastmath
    lets it vectorise the pair sums differently), so a cold start is not bitwise reproducible."""
    root = tmp_path_factory.mktemp("sweep")
    path = write_sweep(root)
    sweep = load_sweep(path)
    warm = run_alone(sweep, points(sweep)[0], root / "warm-up")
    assert warm.returncode == 0, warm.stderr
    result = invoke("sweep", path, "--workers", 2, "--output", root / "out")
    assert result.exit_code == 0, result.output
    return path, root / "out", result.output


# -- the grid --------------------------------------------------------------------------------

def test_grid_is_the_union_of_blocks_times_repeats_with_stable_distinct_ids(tmp_path):
    sweep = load_sweep(write_sweep(tmp_path))
    grid = points(sweep)
    assert len(grid) == 6 and len({p.id for p in grid}) == 6
    assert [p.seed for p in grid] == [0, 1] * 3
    assert grid[0].overrides == ('initial.relax_time=1.0', 'time.t_end=4.0', 'output.every=0.2',
                                 'particles.n=30', 'particles.seed=0')
    assert dict(grid[-1].values) == {"particles.n": 30, "toy_gravity.lambda": 1e6, "time.dt": 0.04}
    assert dict(grid[0].values)["toy_gravity.lambda"] == "auto"   # base value where a block is silent
    assert [p.id for p in points(load_sweep(write_sweep(tmp_path)))] == [p.id for p in grid]


def test_log_range_zip_and_product():
    sweep = parse_sweep({"scene": "sod", "vary": {"shock_tube.n_left": {"start": 50, "stop": 800, "num": 5, "log": True},
                                                "kernel.kind": ["cubic_spline", "wendland_c2"]}})
    assert dict(sweep.blocks[0].params)["shock_tube.n_left"] == (50, 100, 200, 400, 800)
    assert len(points(sweep)) == 10
    zipped = parse_sweep({"scene": "sod", "combine": "zip", "vary": {"shock_tube.n_left": [50, 100],
                                                                "time.cfl": {"start": 0.1, "stop": 0.2, "num": 2}}})
    assert [dict(p.values) for p in points(zipped)] == [{"shock_tube.n_left": 50, "time.cfl": 0.1},
                                                         {"shock_tube.n_left": 100, "time.cfl": 0.2}]


@pytest.mark.parametrize("changes, message", [
    ({"recrod": ["wall_s"]}, "recrod: unknown key; did you mean 'record'?"),
    ({"scene": "nosuchscene"}, "nosuchscene: no such scene file"),
    ({"vary": {"particles.nn": [1, 2]}}, "particles.nn: unknown key; did you mean 'particles.n'?"),
    ({"vary": {"particles.n": [10, 0]}}, "point particles.n=0 repeat 0: particles.n: must be >= 1"),
    ({"record": ["profile_eror"]}, "record: unknown quantity 'profile_eror'; did you mean 'profile_error'?"),
    ({"record": ["sod_density_error"]}, "record: sod_density_error applies to scenes shock_tube"),
    ({"vary": {"particles.n": []}}, "vary particles.n: empty list of values"),
    ({"vary": {}, "repeats": 1}, "vary: nothing to vary"),
    ({"combine": "zip", "vary": {"particles.n": [10, 20], "kernel.kind": ["cubic_spline"]}},
     "zip needs lists of equal length (got particles.n: 2, kernel.kind: 1)"),
    ({"vary": {"particles.n": {"start": 1, "stop": 10}}}, "particles.n.num: expected an integer >= 1"),
    ({"vary": {"particles.seed": [1, 2]}}, "seed_key: particles.seed is also varied"),
    ({"seed_key": "particles.sed"}, "seed_key: particles.sed is not an integer key of scene 'toy_star'"),
])
def test_bad_sweep_file_is_one_line_exit_2_and_writes_nothing(tmp_path, changes, message):
    result = invoke("sweep", write_sweep(tmp_path, **changes), "--output", tmp_path / "out")
    assert result.exit_code == 2, result.output
    assert message in result.output
    assert result.output.count("\n") == 1 and "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


def test_missing_sweep_file_and_plot_of_no_sweep(tmp_path):
    for args in (["sweep", tmp_path / "none.yaml"], ["sweep", "--plot", tmp_path], ["sweep"]):
        result = invoke(*args)
        assert result.exit_code == 2 and result.output.count("\n") == 1, result.output


def test_torn_last_row_is_dropped(tmp_path):
    path = tmp_path / "results.csv"
    path.write_text("id,status\na,ok\nb,o")
    assert list(ResultsTable(path, ["id", "status"]).rows) == ["a"]
    assert path.read_text() == "id,status\na,ok\n"


# -- runs ------------------------------------------------------------------------------------

def test_sweep_gives_bitwise_the_table_of_sphsim_run_one_by_one(tiny_sweep, tmp_path):
    path, out, _ = tiny_sweep
    sweep = load_sweep(path)
    rows = {r["id"]: r for r in rows_of(out)}
    ok = [p for p in points(sweep) if rows[p.id]["status"] == "ok"]
    assert len(ok) == 4
    for n, point in enumerate(ok):
        folder = tmp_path / f"run{n}"
        result = run_alone(sweep, point, folder)
        assert result.returncode == 0, result.stderr
        alone = quantities.measure([q for q in sweep.record if q != "wall_s"], folder)
        assert all(same(rows[point.id][c], v) for c, v in alone.items()), (point, rows[point.id], alone)
        assert rows[point.id]["seed"] == str(point.seed) and float(rows[point.id]["wall_s"]) > 0
    assert math.isfinite(float(rows[ok[0].id]["mode_frequency"]))


def test_a_failing_run_is_recorded_with_its_error_and_the_others_complete(tiny_sweep):
    _, out, output = tiny_sweep
    rows = rows_of(out)
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(rows) == 6 and len(failed) == 2
    assert all(r["toy_gravity.lambda"] == "1000000.0" and r["error"].startswith("SimulationError: ")
               and r["final.total_energy"] == "" for r in failed)
    assert "done 4, failed 2, left 0" in output and "(4 ok, 2 failed, 0 missing)" in output


def test_plot_draws_quantities_and_pareto_front(tiny_sweep):
    _, out, _ = tiny_sweep
    result = invoke("sweep", "--plot", out)
    assert result.exit_code == 0, result.output
    for name in ("sweep.png", "pareto.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # What is drawn is the table: each panel's line is the mean over repeats of its quantity
    # per N, and the red line is the Pareto front of profile_error against wall time.
    from sphsim.sweep.plot import pareto, sweep_figures

    figures = sweep_figures(out)
    ok = [r for r in rows_of(out) if r["status"] == "ok"]
    panels = {ax.get_ylabel(): ax for ax in figures["sweep.png"].axes if ax.get_visible()}
    assert len(panels) == 6   # MAX_PANELS of the quantities that vary
    for quantity, ax in panels.items():
        xs, ys = ax.lines[0].get_data()
        by_n = {n: [float(r[quantity]) for r in ok if float(r["particles.n"]) == n] for n in (30.0, 40.0)}
        assert list(xs) == [30.0, 40.0]
        assert list(ys) == pytest.approx([sum(v) / len(v) for v in by_n.values()], rel=1e-12)
    front = [line for line in figures["pareto.png"].axes[0].lines if line.get_label() == "Pareto front"][0]
    table = [{"wall_s": float(r["wall_s"]), "profile_error": float(r["profile_error"])} for r in ok]
    assert list(front.get_xdata()) == [r["wall_s"] for r in pareto(table, "profile_error")]


def test_killed_sweep_started_again_runs_only_the_missing_runs(tmp_path):
    path = write_sweep(tmp_path, vary=[{"particles.n": [30, 40, 50, 60]}])   # 8 runs
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "sphsim.cli", "sweep", str(path), "--workers", "2", "--output", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / "results.csv").is_file() and len(rows_of(out)) >= 2:
                break
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)   # the sweep and its cluster, like a lost machine
        proc.wait()
    first = rows_of(out)
    assert 2 <= len(first) < 8, "the sweep finished before it could be killed"
    stamps = {r["id"]: (out / r["folder"] / "diagnostics.csv").stat().st_mtime_ns for r in first}
    result = invoke("sweep", path, "--workers", 2, "--output", out)
    assert result.exit_code == 0, result.output
    assert f"skipping {len(first)} finished runs" in result.output
    assert f"running {8 - len(first)} on" in result.output
    rows = rows_of(out)
    assert len(rows) == 8 and len({r["id"] for r in rows}) == 8
    assert all(r["status"] == "ok" for r in rows)
    assert {r["id"]: (out / r["folder"] / "diagnostics.csv").stat().st_mtime_ns
            for r in rows if r["id"] in stamps} == stamps


@pytest.mark.parametrize("allowed_failures, expect", [(0, "failed"), (3, "ok")])
def test_a_worker_that_dies_mid_run_is_retried_or_recorded_failed(tmp_path, allowed_failures, expect):
    """SIGKILL the worker running the first run: with no retries allowed that run is recorded as
    failed (KilledWorker); with dask's default retries it runs again and completes. Never lost."""
    import dask
    from distributed import Client, LocalCluster

    sweep = load_sweep(write_sweep(tmp_path, vary={"particles.n": [400, 30, 40]}, repeats=1,
                                   set={**TINY["set"], "initial.relax_time": 2.0}))
    out = tmp_path / "out"
    with dask.config.set({"distributed.scheduler.allowed-failures": allowed_failures}), \
            LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0", silence_logs=50) as cluster, \
            Client(cluster) as client:
        done = threading.Event()
        thread = threading.Thread(target=lambda: (run_sweep(sweep, out, scheduler=cluster.scheduler_address,
                                                            echo=lambda line: None), done.set()))
        thread.start()
        first = points(sweep)[0]
        victim = None
        for _ in range(2000):
            busy = {w: keys for w, keys in client.processing().items() if any(first.id in k for k in keys)}
            if busy and (out / "runs" / first.name / "snapshot_0000.h5").is_file():
                victim = next(iter(busy))
                break
            time.sleep(0.01)
        assert victim is not None, "the first run never started"
        pid = client.run(os.getpid, workers=[victim])[victim]
        os.kill(pid, signal.SIGKILL)
        thread.join(timeout=120)
    assert done.is_set()
    rows = {r["id"]: r for r in rows_of(out)}
    assert set(rows) == {p.id for p in points(sweep)}
    assert rows[first.id]["status"] == expect
    # A task queued on the same worker dies with it (dask sends a worker up to ~2 tasks per thread).
    assert all(r["status"] == "ok" or (expect == "failed" and r["error"].startswith("KilledWorker: "))
               for r in rows.values())
