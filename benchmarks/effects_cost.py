"""What each effect costs: time per step of the collapse scene with each effect set.

configs/collapse.yaml at N particles (2D, truncated Gaussian, time.dt: auto), full leapfrog
steps through Simulation.advance, warm numba cache. dt is auto because the fixed dt scaled with h
(0.04 sqrt(100/N)) is 14x the Courant step once viscosity and the energy equation heat the
cloud: that run now stops at its first negative internal energy (sphsim.run.validity) instead of
pricing a broken run, as it did before.
Adding an effect adds its term to the generated loop; an effect not named is not in it.

    python benchmarks/effects_cost.py [--n 20000] [--threads 2] [--steps 40]
"""
import argparse
import json
import time
from pathlib import Path

import numba

from sphsim.run.simulation import Simulation
from sphsim.scene.config import load_scene
from machine_load import check_load

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "collapse.yaml"
SETS = [
    ("density only", [], []),
    ("pressure", ["pressure"], []),
    ("+ toy_gravity", ["pressure", "toy_gravity"], []),
    ("+ damping", ["pressure", "toy_gravity", "damping"], []),
    ("+ viscosity", ["pressure", "toy_gravity", "damping", "viscosity"], []),
    ("+ energy (ideal gas)", ["pressure", "toy_gravity", "damping", "viscosity", "energy"],
     ["eos.kind=ideal_gas"]),
    # Not a term but a smoothing scheme: h solved per particle, both kernels per pair, a tree for
    # the neighbours (benchmarks/variable_h_cost.py compares it at equal neighbour counts).
    ("+ variable_h", ["pressure", "toy_gravity", "damping", "viscosity", "energy", "variable_h"],
     ["eos.kind=ideal_gas"]),
]


def time_per_step(n, effects, extra, steps):
    sets = [f"particles.n={n}", "time.t_end=1e9", "output.every=1e5", "time.dt=auto", f"effects={effects}"] + extra
    sim = Simulation(load_scene(CONFIG, sets))
    sim.advance()
    started = time.perf_counter()
    for _ in range(steps):
        sim.advance()
    return (time.perf_counter() - started) / steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20_000)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=40)
    args = parser.parse_args()
    check_load("effects_cost.py")   # before anything is timed
    numba.set_num_threads(args.threads)
    rows = []
    for label, effects, extra in SETS:
        per_step = min(time_per_step(args.n, effects, extra, args.steps) for _ in range(2))
        rows.append((label, per_step))
        print(json.dumps(dict(effects=effects, extra=extra, n=args.n, threads=args.threads,
                              time_per_step_s=per_step)), flush=True)
    print(f"\ncollapse scene, 2D, N = {args.n}, {args.threads} threads, truncated Gaussian (~30 neighbours)")
    print(f"{'effects':<24} {'ms/step':>8} {'vs previous':>12}")
    previous = None
    for label, per_step in rows:
        delta = "" if previous is None else f"{1e3 * (per_step - previous):+.3f} ms"
        print(f"{label:<24} {1e3 * per_step:>8.3f} {delta:>12}")
        previous = per_step


if __name__ == "__main__":
    main()
