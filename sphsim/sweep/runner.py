"""Run a sweep's points on Dask (dask.distributed), recording each run as it finishes.

Dask, not a pool of our own: it schedules on one machine or many with the same code, retries a
task whose worker died (distributed.scheduler.allowed-failures, then KilledWorker), and a user
with a cluster already has a scheduler to point us at. Without --scheduler a LocalCluster of
single-threaded worker processes runs here, one per core, and every run uses one numba thread
(--threads), so concurrent runs do not fight over cores.

The thread count is set inside the task with numba.set_num_threads, not through the workers'
NUMBA_NUM_THREADS: dask applies a worker's env after the spawned process has imported the
parent's __main__, and where that imports numba (a benchmark script) the pool is already
launched at the default size; numba then refuses the changed variable at its next compile.
"""
import logging
import os
import shutil
import time
from contextlib import contextmanager, nullcontext
from pathlib import Path

import yaml

from sphsim.sweep.spec import SweepError, points
from sphsim.sweep.table import ResultsTable, table_columns

RESULTS = "results.csv"
ERROR_CHARS = 400   # a results cell, not a log: a KilledWorker message runs to a paragraph


def one_line(err):
    text = " ".join(f"{err.__class__.__name__}: {err}".split())
    return text if len(text) <= ERROR_CHARS else text[:ERROR_CHARS - 3] + "..."


def execute(scene_data, overrides, folder, record, threads=1):
    """The task: build and run one point into `folder`, then measure it. Never raises: a run
    that fails (bad combination, blow-up) comes back as status 'failed' with its error."""
    import numba

    from sphsim.run.simulation import Simulation, check_memory
    from sphsim.scene.config import scene_with_overrides
    from sphsim.sweep import quantities

    from sphsim.run.lock import FolderLock

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    started = time.perf_counter()
    try:
        # One writer per run folder (a retried task whose first worker still runs is refused)
        with FolderLock(folder) as lock:
            _clear(folder, keep=lock.path.name)   # what an interrupted attempt left: start clean
            scene = scene_with_overrides(scene_data, [*overrides, ("output.dir", str(folder))])  # literal
            check_memory(scene)
            Simulation(scene).run(folder)
            wall = time.perf_counter() - started
            return {**quantities.measure(record, folder, wall), "status": "ok", "wall_s": wall}
    except Exception as err:  # noqa: BLE001 -- recorded, never raised: one run must not stop the sweep
        return {"status": "failed", "wall_s": time.perf_counter() - started, "error": one_line(err)}


def _clear(folder, keep):
    for child in Path(folder).iterdir():
        if child.name != keep:
            shutil.rmtree(child) if child.is_dir() and not child.is_symlink() else child.unlink()


def local_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


@contextmanager
def connect(scheduler=None, workers=None, threads=1):
    """(client, numba threads per run, description): an existing scheduler, or a local cluster
    of `workers` processes (default: as many as the cores hold runs of `threads` threads)."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as err:
            raise SweepError(f"--scheduler: cannot reach {scheduler} ({one_line(err)})") from None
        with client:
            n = len(client.scheduler_info().get("workers", {}))
            yield client, threads, f"the Dask scheduler at {scheduler} ({n} workers now)"
        return
    n = workers or max(1, local_cores() // threads)
    # ":0": any free port for the scheduler's HTTP server, so a second sweep here does not warn
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client, threads, f"a local Dask cluster of {n} workers ({threads} numba thread(s) per run)"


def run_sweep(sweep, output, scheduler=None, workers=None, retry_failed=False, echo=print, connection=None,
              threads=1):
    """Run every point of `sweep` not yet in DIR/results.csv; returns {ok, failed, total, table}.

    `connection` (what connect() yields) lets several sweeps share one cluster (the benchmark)."""
    out = Path(output).resolve()
    grid = points(sweep)          # validates every point before anything is written
    with _locked(out):            # one sweep per folder: two would both append to results.csv
        return _run_grid(sweep, grid, out, scheduler, workers, retry_failed, echo, connection, threads)


def _locked(out):
    from sphsim.run.lock import locked

    return locked(out, SweepError, "--output")


def _run_grid(sweep, grid, out, scheduler, workers, retry_failed, echo, connection, threads):
    table = ResultsTable(out / RESULTS, table_columns(sweep))
    if retry_failed:
        table.drop({i for i, r in table.rows.items() if r["status"] != "ok"})
    todo = [p for p in grid if p.id not in table.rows]
    stray = len(set(table.rows) - {p.id for p in grid})
    echo(f"sweep: {len(grid)} runs; skipping {len(grid) - len(todo)} finished runs already in {table.path}"
         + (f" ({stray} rows there belong to points no longer in the sweep; kept)" if stray else ""))
    if todo:
        with nullcontext(connection) if connection else connect(scheduler, workers, threads) as (c, n, where):
            _prepare(sweep, out)   # only once connected: an unreachable scheduler writes nothing
            _submit_all(c, n, sweep, todo, out, table, echo, where)
    statuses = [table.rows[p.id]["status"] for p in grid if p.id in table.rows]
    ok, failed = statuses.count("ok"), len(statuses) - statuses.count("ok")
    echo(f"results: {table.path} ({ok} ok, {failed} failed, {len(grid) - len(statuses)} missing)")
    return {"ok": ok, "failed": failed, "total": len(grid), "table": table.path}


def _prepare(sweep, out):
    """The output folder, with the sweep as run beside its results (what --plot reads)."""
    try:
        (out / "runs").mkdir(parents=True, exist_ok=True)
        tmp = out / ".sweep.yaml.tmp"
        tmp.write_text(yaml.safe_dump(sweep.to_dict(), sort_keys=False))
        os.replace(tmp, out / "sweep.yaml")
    except OSError as err:
        raise SweepError(f"--output: cannot write to {out} ({err.strerror})") from None


def _submit_all(client, threads, sweep, todo, out, table, echo, where):
    from distributed import as_completed

    echo(f"running {len(todo)} on {where}")
    data, record = sweep.scene_data(), list(sweep.record)
    futures = {}
    for p in sorted(todo, key=lambda p: -p.particles):   # longest first: no worker idles at the end
        future = client.submit(execute, data, p.overrides, str(out / "runs" / p.name), record, threads,
                               key=f"sphsim-run-{p.id}-{os.urandom(3).hex()}", pure=False,
                               priority=p.particles)
        futures[future] = p
    started, counts = time.perf_counter(), {"ok": 0, "failed": 0}
    for future in as_completed(futures):
        point = futures.pop(future)
        try:
            result = future.result()
        except Exception as err:  # noqa: BLE001 -- KilledWorker after the retries, a lost scheduler: a failed row
            result = {"status": "failed", "error": one_line(err)}
        table.append(_row(point, result, out))
        counts[result["status"]] += 1
        echo(_progress(point, result, counts, len(futures), time.perf_counter() - started))


def _row(point, result, out):
    return {"id": point.id, **dict(point.values), "seed": point.seed,
            "folder": str(Path("runs") / point.name), **result}


def _progress(point, result, counts, left, elapsed):
    done = counts["ok"] + counts["failed"]
    eta = elapsed / done * left
    what = " ".join(f"{k}={v}" for k, v in point.values) + (f" seed={point.seed}" if point.seed is not None else "")
    wall = f"{result['wall_s']:.2f} s" if "wall_s" in result else "-"
    line = (f"{result['status']:<6} {what}  [{wall}]   done {counts['ok']}, failed {counts['failed']}, "
            f"left {left}, ETA {_duration(eta)}")
    return line + (f"\n       {result['error']}" if result["status"] != "ok" else "")


def _duration(seconds):
    seconds = round(seconds)
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}" if seconds >= 3600 \
        else f"{seconds // 60}:{seconds % 60:02d}"
