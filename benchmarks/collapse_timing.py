"""Time per step and particle-updates per second of the collapse scene, and start-up time.

Runs configs/collapse.yaml (2D, truncated Gaussian, effects pressure + toy_gravity + damping) at
N = 1e3, 1e4, 1e5 on 1 and 2 numba threads (dt scaled with h, so every N runs at the Courant
number of the lecture's N = 100), timing steps after the first (compiled) one, then times the
whole `sphsim run configs/collapse.yaml` process cold (empty numba and sphsim caches) and cached,
wall and CPU time (its compile servers included). Prints one JSON line per case and a table.

    python benchmarks/collapse_timing.py [--sizes 1000,10000,100000] [--threads 1,2] [--compare-inprocess 3]
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from sphsim.run.simulation import Simulation
from sphsim.scene.config import load_scene
from machine_load import check_load

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "collapse.yaml"


def mean_neighbours(sim):
    """Mean number of neighbours within the kernel support (self excluded), from the cell list."""
    from sphsim.engine.neighbours.cell_list import build_cells

    S, cut, dim = sim.state, sim.forces.cut, sim.scene.dim
    cells = build_cells(S.x, dim, cut)
    xs = S.x[:, cells.order]
    sample = np.linspace(0, S.m.size - 1, min(S.m.size, 2000)).astype(int)
    counts = []
    for i in sample:
        cand = np.concatenate([np.arange(lo, hi) for lo, hi in cells.rows[cells.cell_of[i]]])
        counts.append(int((((xs[:dim, cand] - xs[:dim, i:i + 1]) ** 2).sum(axis=0) < cut**2).sum()) - 1)
    return float(np.mean(counts))


def time_steps(n, threads, min_seconds=2.0):
    numba.set_num_threads(threads)
    # dt scales with h ~ N^-1/2 so the Courant number stays that of the lecture's N = 100 run;
    # with dt = 0.04 at N = 1e5 the cloud would fly apart and the timing would measure nothing.
    dt = 0.04 * (100 / n) ** 0.5
    sim = Simulation(load_scene(CONFIG, [f"particles.n={n}", "time.t_end=1e9", "output.every=1e9", f"time.dt={dt}"]))
    sim.advance()   # first step: any compilation happens here
    steps, started = 0, time.perf_counter()
    while time.perf_counter() - started < min_seconds or steps < 5:
        sim.advance()
        steps += 1
    per_step = (time.perf_counter() - started) / steps
    return dict(case="step", n=n, dim=2, threads=threads, steps=steps, time_per_step_s=per_step,
                particle_updates_per_s=n / per_step, mean_neighbours=mean_neighbours(sim))


def time_startup(label, env):
    """Whole `sphsim run configs/collapse.yaml` process: wall time, and CPU time of it and its
    compile servers (on a busy machine the CPU time is the steadier number)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([sys.executable, "-m", "sphsim.cli", "run", str(CONFIG), "-o", out],
                       env=env, check=True, capture_output=True)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return dict(case=f"startup_{label}", wall_s=wall, cpu_s=cpu)


def startup_rows(compare_repeats=0):
    """Cold (empty caches) then cached starts; with compare_repeats > 0, also cold starts with
    numba compiling in the process itself (SPHSIM_COMPILE=inprocess), interleaved, so many times."""
    variants = [("cold", {})] + [("cold_inprocess", {"SPHSIM_COMPILE": "inprocess"})] * bool(compare_repeats)
    for _ in range(max(compare_repeats, 1)):
        for label, extra in variants:
            with tempfile.TemporaryDirectory() as cache:
                env = dict(os.environ, NUMBA_CACHE_DIR=f"{cache}/numba", SPHSIM_CACHE_DIR=f"{cache}/sphsim", **extra)
                yield time_startup(label, env)
                if label == "cold":
                    yield time_startup("cached", env)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1000,10000,100000")
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--compare-inprocess", type=int, default=0, metavar="REPEATS",
                        help="also time cold starts with numba compiling in-process, interleaved, REPEATS times")
    args = parser.parse_args()
    load = check_load("collapse_timing.py")   # before anything is timed
    rows = []
    for n in [int(n) for n in args.sizes.split(",") if n]:
        for threads in map(int, args.threads.split(",")):
            rows.append(dict(time_steps(n, threads), **load))
            print(json.dumps(rows[-1]), flush=True)
    for row in startup_rows(args.compare_inprocess):
        rows.append(dict(row, **load))
        print(json.dumps(rows[-1]), flush=True)
    print(f"\nmachine: {os.cpu_count()} cores, numba {numba.__version__}, collapse scene 2D")
    print(f"{'N':>8} {'threads':>7} {'neighbours':>10} {'ms/step':>9} {'updates/s':>11}")
    for r in rows:
        if r["case"] == "step":
            print(f"{r['n']:>8} {r['threads']:>7} {r['mean_neighbours']:>10.1f} "
                  f"{1e3 * r['time_per_step_s']:>9.3f} {r['particle_updates_per_s']:>11.3g}")
    for r in rows:
        if r["case"].startswith("startup"):
            print(f"sphsim run configs/collapse.yaml, {r['case'][8:]:>14}: {r['wall_s']:.2f} s "
                  f"(CPU {r['cpu_s']:.2f} s)")


if __name__ == "__main__":
    main()
