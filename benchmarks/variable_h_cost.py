"""What variable h costs against fixed h at equal mean neighbour count, and on a dense clump.

Cases (one JSON line each, then a table):
  star   a settled 2D toy star (relaxed with variable h), cubic spline, pressure + toy gravity +
         damping, fixed dt 0.005: variable h against fixed h whose kernel.h gives the same mean
         neighbour count (pairs inside the support, self excluded), from the same positions.
  cloud  the collapse scene's random cloud (2D, N = 2e4 by default), all effects, dt: auto: the same pair.
  clump  1e4 particles inside 1e-3 R beside a 300-particle star, variable h, against a uniform
         star of the same N with variable h (dt: auto).
Mean Newton-Raphson passes per particle and evaluation, and how often the neighbour lists were
cut afresh (they are kept while particles stay within their skin), come from the adaptive
scheme's counters.

    python benchmarks/variable_h_cost.py --case star --threads 1
    python benchmarks/variable_h_cost.py --case cloud --threads 2
"""
import argparse
import json
import time

import numba
import numpy as np
from scipy.spatial import cKDTree

from sphsim.engine import kernels
from sphsim.engine.particles import new_particles
from sphsim.run.simulation import Simulation
from sphsim.scene.config import scene_from_dict


def neighbour_count(S, dim, support):
    """Mean number of j != i with r_ij < support * h_i."""
    x = S.x[:dim].T
    tree = cKDTree(x)
    counts = [len(tree.query_ball_point(x[i], support * S.h[i])) - 1 for i in range(x.shape[0])]
    return float(np.mean(counts))


def matched_h(S, dim, support, target):
    """The one h whose mean neighbour count on these positions is `target` (bisection)."""
    x = S.x[:dim].T
    tree = cKDTree(x)
    lo, hi = 0.2 * np.median(S.h), 5.0 * np.median(S.h)
    for _ in range(30):
        h = 0.5 * (lo + hi)
        mean = 2.0 * len(tree.query_pairs(support * h)) / x.shape[0]
        lo, hi = (h, hi) if mean < target else (lo, h)
    return 0.5 * (lo + hi)


def time_steps(sim, steps):
    sim.advance()
    started = time.process_time()
    wall = time.perf_counter()
    for _ in range(steps):
        sim.advance()
    return (time.perf_counter() - wall) / steps, (time.process_time() - started) / steps


def restart(sections, S):
    sim = Simulation(scene_from_dict(sections))
    sim.state = sim.forces(new_particles(S.x.copy(), S.v.copy(), S.m.copy(), S.h.copy(), u=S.u.copy()))
    return sim


def compare(label, base, S, steps, kernel):
    """Variable h against fixed h at the variable-h run's mean neighbour count, from state S."""
    support = kernels.kernel_module(kernel).SUPPORT
    dim = base["dim"]
    variable = restart({**base, "effects": base["effects"] + ["variable_h"]}, S)
    ngb = neighbour_count(variable.state, dim, support)
    h = matched_h(variable.state, dim, support, ngb)
    fixed = restart({**base, "kernel": {**base["kernel"], "h": h}}, S)
    unpredicted = restart({**base, "effects": base["effects"] + ["variable_h"]}, S)
    unpredicted.forces.smoothing.predict = False
    rows = []
    runs = (("fixed", fixed), ("variable", variable), ("variable, h not predicted", unpredicted)) * 2
    for name, sim in runs:
        counters = getattr(sim.forces.smoothing, "iterations", None)
        before = dict(counters) if counters else None
        wall, cpu = time_steps(sim, steps)
        passes = builds = None
        if counters:
            passes = (counters["passes"] - before["passes"]) / (counters["particles"] - before["particles"])
            builds = (counters["builds"] - before["builds"]) / (counters["evaluations"] - before["evaluations"])
        rows.append(dict(case=label, smoothing=name, n=S.m.size, dim=dim, threads=numba.get_num_threads(),
                         mean_neighbours=neighbour_count(sim.state, dim, support),
                         wall_per_step_s=wall, cpu_per_step_s=cpu, passes_per_particle=passes,
                         list_builds_per_evaluation=builds))
        print(json.dumps(rows[-1]), flush=True)
    for key in ("wall_per_step_s", "cpu_per_step_s"):
        best = {name: min(r[key] for r in rows if r["smoothing"] == name) for name, _ in runs}
        print(f"{label}: variable / fixed h, {key.split('_')[0]} time per step = {best['variable'] / best['fixed']:.2f} "
              f"(h not predicted: {best['variable, h not predicted'] / best['fixed']:.2f}; best of two "
              f"interleaved runs each)", flush=True)


def star(steps, n=1600):
    base = dict(dim=2, effects=["damping", "pressure", "toy_gravity"], particles={"n": n},
                kernel={"kind": "cubic_spline"}, time={"dt": 0.005, "t_end": 1e9}, output={"every": 1e9})
    relax = Simulation(scene_from_dict({**base, "effects": base["effects"] + ["variable_h"],
                                        "time": {"dt": "auto", "t_end": 8.0}, "output": {"every": 8.0}}))
    while not relax.finished:
        relax.advance()
    compare("settled 2D star", base, relax.state, steps, "cubic_spline")


def cloud(steps, n=20_000):
    # dt: auto. With effects_cost.py's fixed dt (0.04 sqrt(100/N)) this cloud blows apart within
    # ten steps under variable h (before and after the tree: every h at h_max by step 7).
    dt = "auto"
    base = dict(dim=2, effects=["damping", "energy", "pressure", "toy_gravity", "viscosity"],
                eos={"kind": "ideal_gas"}, particles={"n": n}, kernel={"kind": "truncated_gaussian"},
                time={"dt": dt, "t_end": 1e9}, output={"every": 1e9})
    sim = Simulation(scene_from_dict(base))
    compare("random cloud", base, sim.state, steps, "truncated_gaussian")


def clump(steps, n=10_000):
    """n particles inside 1e-3 R at 2 R from a 300-particle star (tests/test_hard_cases' scene)
    against a uniform star of n + 300, both with variable h and dt: auto."""
    base = dict(dim=2, effects=["damping", "pressure", "toy_gravity", "variable_h"], particles={"n": n + 300},
                kernel={"kind": "cubic_spline"}, time={"dt": "auto", "t_end": 1e9}, output={"every": 1e9},
                variable_h={"h_min": 1e-9})
    uniform = Simulation(scene_from_dict(base))
    star = Simulation(scene_from_dict({**base, "particles": {"n": 300}})).state
    core = Simulation(scene_from_dict({**base, "particles": {"n": n}})).state
    x = np.concatenate([star.x, 1e-3 * core.x + np.array([[1.5], [0.0], [0.0]])], axis=1)
    h = np.concatenate([star.h, 1e-3 * core.h])
    m = np.concatenate([star.m, core.m])
    dense = restart(base, new_particles(x, np.zeros_like(x), m, h))
    for name, sim in (("uniform star", uniform), ("star + clump 1e-3 R", dense)) * 2:
        wall, cpu = time_steps(sim, steps)
        print(json.dumps(dict(case=name, n=n + 300, dim=2, threads=numba.get_num_threads(), wall_per_step_s=wall,
                              cpu_per_step_s=cpu, h_min=float(sim.state.h.min()),
                              h_max=float(sim.state.h.max()))), flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", choices=["star", "cloud", "clump"], default="star")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--n", type=int)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    case = dict(star=star, cloud=cloud, clump=clump)[args.case]
    case(args.steps, **({"n": args.n} if args.n else {}))


if __name__ == "__main__":
    main()
