"""Particle-updates per second of sphsim's engine on the C reference's work, and the ratio to it.

The case is benchmarks/sph_ref.c's (the project's C reference step): uniform random particles in the unit box, cubic spline,
fixed h giving the requested neighbour count, density + symmetric pressure force with
P = 0.1 rho^2 (polytropic k = 0.1, n = 1). It runs through sphsim's own Forces (cell list, generated
drivers), timing each evaluation after a warm-up one. One JSON line per case:

    python benchmarks/throughput.py --dim 2 --n 100000 --neighbours 31 --steps 20 --threads 2 --compare-c

--effects adds terms to the scene (e.g. pressure,viscosity) to price them on the same case.
"""
import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from sphsim.engine.forces import Forces
from sphsim.engine.particles import new_particles
from sphsim.scene.config import scene_from_dict
from sphsim.scene.toy_star import derive
from machine_load import check_load

C_SOURCE = Path(__file__).resolve().parent / "sph_ref.c"
# The build command its header documents; CC picks another compiler (gcc, clang).
C_BUILD = ["-O3", "-march=native", "-ffast-math", "-fopenmp"]
UNIT_BALL = {1: 2.0, 2: math.pi, 3: 4.0 / 3.0 * math.pi}


def reference_case(dim, n, neighbours):
    """Positions and h exactly as sph_ref.c sets them up (its RNG differs: same statistics)."""
    support = (neighbours / (n * UNIT_BALL[dim])) ** (1.0 / dim)
    x = np.zeros((3, n))
    x[:dim] = np.random.default_rng(1).random((dim, n))
    return x, support / 2.0


def mean_neighbours(cells, x, dim, cut, sample=2000):
    idx = np.linspace(0, x.shape[1] - 1, min(sample, x.shape[1])).astype(np.int64)
    total = 0
    for i in idx:
        cand = np.concatenate([np.arange(lo, hi) for lo, hi in cells.rows[cells.cell_of[i]]])
        total += int((((x[:dim, cand] - x[:dim, i:i + 1]) ** 2).sum(axis=0) < cut * cut).sum()) - 1
    return total / idx.size


def run_sphsim(dim, n, neighbours, steps, threads, effects):
    numba.set_num_threads(threads)
    x, h = reference_case(dim, n, neighbours)
    scene = scene_from_dict({"dim": dim, "effects": effects, "kernel": {"kind": "cubic_spline", "h": h},
                             "eos": {"k": 0.1, "n": 1.0}, "toy_gravity": {"lambda": 1.0}})
    forces = Forces(scene, derive(scene))
    S = forces(new_particles(x, np.zeros((3, n)), np.full(n, 1.0 / n), h))   # compile + warm up
    # A second untimed evaluation: the re-ordering double-buffers the state (sphsim.engine.smoothing.
    # Reorder), so this one allocates and first touches the second buffer (at N = 1e6 its page
    # faults doubled the first timed step's neighbour search, 55-66 ms against 31). The C
    # reference likewise leaves its first step untimed.
    S = forces(S)
    forces.timings = dict.fromkeys(forces.timings, 0.0)
    started, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        S = forces(S)
    per_step = (time.perf_counter() - started) / steps
    cpu_per_step = (time.process_time() - cpu) / steps
    ngb = mean_neighbours(forces.last_cells, S.x, dim, forces.cut)
    return dict(code="sphsim", dim=dim, n=n, threads=threads, effects=effects, steps=steps,
                time_per_step_s=per_step, cpu_per_step_s=cpu_per_step, particle_updates_per_s=n / per_step,
                # density and force loops each visit every neighbour and the particle itself
                pair_interactions_per_s=2 * n * (ngb + 1) / per_step,
                mean_neighbours=ngb,
                split_s={k: v / steps for k, v in forces.timings.items()},
                peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def _children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_c(source, dim, n, neighbours, steps, threads):
    """The C reference's time per step; its CPU time per step from a run of `steps` less one of
    a single step (which takes out the set-up), for comparisons on a shared machine."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    with tempfile.TemporaryDirectory() as tmp:
        binary = Path(tmp) / "sph_ref"
        subprocess.run([os.environ.get("CC", "cc"), *C_BUILD, str(source), "-o", str(binary), "-lm"], check=True)
        cpu = []
        for count in (1, steps + 1):
            before = _children_cpu()
            out = subprocess.run([str(binary), str(dim), str(n), str(neighbours), str(count)], check=True,
                                 capture_output=True, text=True, env=env)
            cpu.append(_children_cpu() - before)
    fields = {k: v.rstrip("s") for k, v in (item.split("=") for item in out.stdout.split()[1:])}
    return dict(code="c_reference", dim=dim, n=n, threads=threads, time_per_step_s=float(fields["per_step"]),
                cpu_per_step_s=(cpu[1] - cpu[0]) / steps,
                particle_updates_per_s=1e6 * float(fields["Mupd/s"]), mean_neighbours=float(fields["ngb"]),
                split_s={"density": float(fields["dens"]), "force": float(fields["force"])})


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dim", type=int, default=2)
    parser.add_argument("--n", type=int, default=100_000)
    parser.add_argument("--neighbours", type=float, default=31.0)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--effects", default="pressure")
    parser.add_argument("--compare-c", nargs="?", const=str(C_SOURCE), default=None, metavar="SOURCE",
                        help=f"also build and run the C reference (default {C_SOURCE})")
    parser.add_argument("--repeat", type=int, default=1, help="alternate sphsim and C this many times")
    args = parser.parse_args()
    load = check_load("throughput.py")   # before anything is timed
    if args.compare_c and not Path(args.compare_c).is_file():
        sys.exit(f"--compare-c: {args.compare_c} not found")
    for _ in range(args.repeat):
        ours = run_sphsim(args.dim, args.n, args.neighbours, args.steps, args.threads, args.effects.split(","))
        ours.update(load)
        print(json.dumps(ours), flush=True)
        if args.compare_c:
            ref = run_c(args.compare_c, args.dim, args.n, args.neighbours, args.steps, args.threads)
            ref["ratio_sphsim_over_c"] = ours["time_per_step_s"] / ref["time_per_step_s"]
            ref["cpu_ratio_sphsim_over_c"] = ours["cpu_per_step_s"] / ref["cpu_per_step_s"]
            ref.update(load)
            print(json.dumps(ref), flush=True)


if __name__ == "__main__":
    main()
