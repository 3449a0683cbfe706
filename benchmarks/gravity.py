"""What self-gravity's accuracy costs: the tree's force error against the direct sum, and its
time, by opening angle and multipole order; and one gravity evaluation against one hydro
evaluation (density + forces) of the same particles, at two N (the N log N check).

    python benchmarks/gravity.py [--n 100000] [--cost-n 100000 1000000] [--threads 2] [--docs]

Particles: the polytrope scene's start (configs/polytrope.yaml: n = 1, 3D, Wendland C4, variable
h solved by one hydro evaluation), a lattice stretched to the Lane-Emden profile. The reference
is the direct sum at `--sample` particles drawn at random (all N sources each), in NumPy from
the softening tables: an implementation apart from the walk's. Prints one JSON line per setting,
then a table; --docs writes docs/gravity_cost.csv, docs/gravity_cost.png and
docs/gravity_scaling.csv (the cost rows).
"""
import argparse
import csv
import json
import time
from pathlib import Path

import numba
import numpy as np

from machine_load import check_load

ROOT = Path(__file__).resolve().parent.parent
ANGLES = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0)


def star(n):
    """The polytrope's start with its h and rho from one evaluation, and a scene without gravity."""
    import sphsim
    from sphsim.engine.forces import Forces
    from sphsim.scene.registry import derive, scene_module

    scene = sphsim.load_scene("polytrope", {"particles.n": n})
    derived = derive(scene)
    S, _ = scene_module("polytrope").initial_state(scene, derived, relax=None)
    forces = Forces(scene, derived)
    S = forces(S)
    return scene, derived, S.__class__(*[a.copy() for a in S]), forces


def reference(S, sample, soft, G=1.0, chunk=200):
    """Direct-sum accelerations at particles `sample` from all of S, from the softening tables."""
    x, m, h = S.x, S.m, S.h
    q_grid = np.arange(soft.force.size) * soft.step
    out = np.empty((3, sample.size))
    for lo in range(0, sample.size, chunk):
        idx = sample[lo:lo + chunk]
        d = x[:, idx, None] - x[:, None, :]
        r = np.sqrt((d * d).sum(axis=0))
        f = np.zeros_like(r)
        for hh in (h[idx, None], h[None, :]):
            q = r / hh
            inside = q < soft.support
            newton = 1.0 / np.where(r > 0, r, 1.0) ** 3   # r = 0 (the particle itself) is zeroed below
            f += 0.5 * np.where(inside, np.interp(np.minimum(q, soft.support), q_grid, soft.force) / hh**3, newton)
        f[r == 0] = 0.0
        out[:, lo:lo + chunk] = -G * (m[None, None, :] * f[None] * d).sum(axis=2)
    return out


def errors(acc, exact):
    err = np.linalg.norm(acc - exact, axis=0) / np.linalg.norm(exact, axis=0)
    return float(np.median(err)), float(np.percentile(err, 99))


def timed(fn, repeat=2):
    fn()   # compiled and warm
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def accuracy(n, sample_size, seed=0):
    from sphsim.engine.gravity import Field

    scene, _, S, _ = star(n)
    sample = np.random.default_rng(seed).choice(n, size=min(sample_size, n), replace=False)
    field = Field(scene.kernel.kind, 1.0, 0.5)
    exact = reference(S, sample, field.soft)
    rows = []
    for multipole in ("quadrupole", "monopole"):
        for theta in ANGLES:
            field = Field(scene.kernel.kind, 1.0, theta, multipole=multipole)
            seconds = timed(lambda: field(S.x, S.m, S.h, S.ids))
            median, p99 = errors(field(S.x, S.m, S.h, S.ids).acc[:, sample], exact)
            rows.append(dict(n=n, multipole=multipole, opening_angle=theta, median_error=median, p99_error=p99,
                             seconds=seconds))
            print(json.dumps(rows[-1]), flush=True)
    return rows


def cost(n):
    """One force evaluation of the polytrope (pressure, self-gravity, variable h: density, h,
    forces, the tree walk and the softening correction in the force loop) against the same
    evaluation without self-gravity: the difference is what gravity costs."""
    import sphsim
    from sphsim.engine.forces import Forces
    from sphsim.scene.registry import derive

    scene, derived, S, _ = star(n)
    hydro = sphsim.load_scene("polytrope", {"particles.n": n, "effects": ["pressure", "self_gravity", "variable_h"]})
    with_gravity = Forces(hydro, derived)
    without = Forces(hydro, derived)
    copy = lambda: S.__class__(*[a.copy() for a in S])
    state_a, state_b = copy(), copy()
    without(state_b)   # its field once, then never again: the loops run as with gravity, the walk not
    without._fill_fields = lambda state: None
    repeat = min(10, max(2, 1_000_000 // n))   # the difference of two times: more tries at small N
    total_s = timed(lambda: with_gravity(state_a), repeat)
    hydro_s = timed(lambda: without(state_b), repeat)
    row = dict(n=n, gravity_s=total_s - hydro_s, hydro_s=hydro_s, ratio=(total_s - hydro_s) / hydro_s)
    print(json.dumps(row), flush=True)
    return row


def figure(rows, path):
    from sphsim.viz._figure import save, subplots

    fig, ax = subplots(figsize=(7, 4.6), constrained_layout=True)
    for multipole, marker in (("quadrupole", "o-"), ("monopole", "s--")):
        mine = [r for r in rows if r["multipole"] == multipole]
        ax.loglog([r["seconds"] for r in mine], [r["median_error"] for r in mine], marker, label=f"{multipole}: median")
        ax.loglog([r["seconds"] for r in mine], [r["p99_error"] for r in mine], marker, alpha=0.4,
                  label=f"{multipole}: 99th percentile")
        for r in mine:
            ax.annotate(f"{r['opening_angle']:g}", (r["seconds"], r["median_error"]), fontsize=7,
                        textcoords="offset points", xytext=(3, 3))
    ax.axhline(1e-3, color="k", lw=0.6, ls=":")
    ax.set_xlabel("seconds per evaluation")
    ax.set_ylabel("relative force error against the direct sum")
    ax.set_title(f"self-gravity, polytrope N = {rows[0]['n']}: opening angle (labels) and multipoles")
    ax.legend(fontsize=8)
    save(fig, path, dpi=100)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--sample", type=int, default=2000)
    ap.add_argument("--cost-n", type=int, nargs="*", default=[100_000, 1_000_000])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--docs", action="store_true")
    args = ap.parse_args()
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    load = check_load("gravity")
    rows = accuracy(args.n, args.sample) if args.n else []
    costs = [cost(n) for n in args.cost_n]
    print(f"\nself-gravity on the polytrope's start, {numba.get_num_threads()} threads, load {load['load_1min']}")
    print(f"{'multipole':>10} {'theta':>6} {'median':>10} {'99th':>10} {'seconds':>8}")
    for r in rows:
        print(f"{r['multipole']:>10} {r['opening_angle']:>6g} {r['median_error']:>10.2e} {r['p99_error']:>10.2e} "
              f"{r['seconds']:>8.3f}")
    good = [r for r in rows if r["median_error"] <= 1e-3 and r["p99_error"] <= 1e-2]
    if good:
        best = min(good, key=lambda r: r["seconds"])
        print(f"cheapest for median <= 1e-3 and 99th <= 1e-2: {best['multipole']}, opening angle "
              f"{best['opening_angle']:g} ({best['seconds']:.3f} s)")
    for c in costs:
        print(f"N = {c['n']}: gravity {c['gravity_s']:.3f} s, hydro {c['hydro_s']:.3f} s, ratio {c['ratio']:.2f}")
    if len(costs) >= 2:
        a, b = costs[0], costs[-1]
        print(f"gravity t(N = {b['n']}) / t(N = {a['n']}) = {b['gravity_s'] / a['gravity_s']:.1f} "
              f"(N log N: {b['n'] * np.log(b['n']) / (a['n'] * np.log(a['n'])):.1f}, N^2: {(b['n'] / a['n'])**2:.0f})")
    if args.docs:
        with open(ROOT / "docs" / "gravity_cost.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=[*rows[0], "load"])
            writer.writeheader()
            for r in rows:
                writer.writerow({**r, "load": load["load_1min"]})
        figure(rows, ROOT / "docs" / "gravity_cost.png")
        with open(ROOT / "docs" / "gravity_scaling.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=[*costs[0], "load"])
            writer.writeheader()
            for c in costs:
                writer.writerow({**c, "load": load["load_1min"]})


if __name__ == "__main__":
    main()
