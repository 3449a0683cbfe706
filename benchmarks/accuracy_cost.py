"""The price of accuracy: error against wall time for each knob, over the verification cases.

Knobs: particle count (over two decades, for each kernel), kernel, smoothing length (a factor
on the scene's h rule) and time step (the Courant factor of dt: auto). Cases: the 2D static star
(L1 density error), the 1D m = 2 mode (frequency error) and the Sod tube (L1 density error at
t = 0.2). Runs one after another on this machine (numba threads: --threads), writes a CSV and a
log-log plot of error against time with each case's Pareto front, and prints the cheapest
setting that reaches 10%, 1% and 0.1% error on each case.

    python benchmarks/accuracy_cost.py [--quick] [--threads 2] [--out output/accuracy_cost]
(Fixed against variable h joins the sweep when variable smoothing lengths exist.)
"""
import argparse
import csv
import json
import tempfile
from pathlib import Path

import numba

from sphsim import verify

KERNELS = ["truncated_gaussian", "cubic_spline", "wendland_c2"]


def case_runner(case):
    if case == "static_2d":
        return lambda n, knobs, out: verify.static_profile(2, n, out, knobs)[0]
    if case == "mode_2":
        return lambda n, knobs, out: verify.linear_mode(2, n, out, knobs=knobs)[0]
    return lambda n, knobs, out: next(r for r in verify.shock_tube(n, out, knobs) if "density" in r["quantity"])


def settings(case, quick):
    """(n, knobs) pairs: an N sweep per kernel, then h factor and Courant factor at a middle N."""
    sizes = {"static_2d": [100, 200, 400, 800, 1600, 3200, 6400, 12800],
             "mode_2": [25, 50, 100, 200, 400, 800, 1600, 3200],
             "sod": [50, 100, 200, 400, 800, 1600, 3200, 6400]}[case]
    if quick:
        sizes = sizes[::2][:3]
    mid = sizes[len(sizes) // 2]
    runs = [(n, {"kernel": k}) for k in KERNELS for n in sizes]
    runs += [(mid, {"kernel": "cubic_spline", "h_factor": f}) for f in (0.8, 1.3, 1.6)]
    runs += [(mid, {"kernel": "cubic_spline", "cfl": c}) for c in (0.15, 0.6)]
    return runs


def pareto(rows):
    """Rows no other row beats on both wall time and error."""
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: (r["wall_s"], r["error"])):
        if r["error"] < best:
            front.append(r)
            best = r["error"]
    return front


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default="output/accuracy_cost")
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for case in ("static_2d", "mode_2", "sod"):
        run = case_runner(case)
        smallest = min(n for n, _ in settings(case, args.quick))
        for kernel in KERNELS:   # compile first: wall times below are warm
            with tempfile.TemporaryDirectory() as tmp:
                run(smallest, {"kernel": kernel}, tmp)
        for n, knobs in settings(case, args.quick):
            with tempfile.TemporaryDirectory() as tmp:
                result = run(n, knobs, tmp)
            knobs = {"kernel": "truncated_gaussian", "h_factor": 1.0, "cfl": 0.3,
                     **({"kernel": "cubic_spline"} if case == "sod" else {}), **knobs}
            rows.append(dict(case=case, n=n, **knobs, error=result["error"], wall_s=result["wall_s"]))
            print(json.dumps(rows[-1]), flush=True)
    with open(out / "accuracy_cost.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    report(rows)
    draw(rows, out / "accuracy_cost.png")
    print(f"\ntable: {out / 'accuracy_cost.csv'}\nplot: {out / 'accuracy_cost.png'}")


def report(rows):
    print(f"\n{'case':<10} {'target':>7}  cheapest setting that reaches it")
    for case in ("static_2d", "mode_2", "sod"):
        mine = [r for r in rows if r["case"] == case]
        for target in (0.1, 0.01, 0.001):
            ok = [r for r in mine if r["error"] <= target]
            if not ok:
                print(f"{case:<10} {target:>7.1%}  not reached (best {min(r['error'] for r in mine):.2%})")
                continue
            r = min(ok, key=lambda r: r["wall_s"])
            print(f"{case:<10} {target:>7.1%}  N = {r['n']}, {r['kernel']}, h x {r['h_factor']}, "
                  f"cfl {r['cfl']}: error {r['error']:.3%} in {r['wall_s']:.2f} s")


def draw(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    markers = {"truncated_gaussian": "o", "cubic_spline": "s", "wendland_c2": "^"}
    for ax, case in zip(axes, ("static_2d", "mode_2", "sod")):
        mine = [r for r in rows if r["case"] == case]
        for kernel, marker in markers.items():
            sweep = [r for r in mine if r["kernel"] == kernel and r["h_factor"] == 1.0 and r["cfl"] == 0.3]
            ax.loglog([r["wall_s"] for r in sweep], [r["error"] for r in sweep], marker + "-", alpha=0.7,
                      label=f"{kernel}, N sweep")
        other = [r for r in mine if r["h_factor"] != 1.0 or r["cfl"] != 0.3]
        ax.loglog([r["wall_s"] for r in other], [r["error"] for r in other], "x", color="k",
                  label="h factor / cfl varied")
        front = pareto(mine)
        ax.loglog([r["wall_s"] for r in front], [r["error"] for r in front], "-", color="red", lw=2.5,
                  alpha=0.4, label="Pareto front")
        for target in (0.1, 0.01, 0.001):
            ax.axhline(target, color="0.8", lw=0.8, ls=":")
        ax.set_xlabel("wall time [s] (2 cores)")
        ax.set_ylabel("relative error")
        ax.set_title({"static_2d": "2D static star: L1 density", "mode_2": "1D mode m = 2: frequency",
                      "sod": "Sod tube t = 0.2: L1 density"}[case])
        ax.grid(True, which="both", alpha=0.2)
    axes[0].legend(fontsize=8)
    fig.savefig(path, dpi=100)


if __name__ == "__main__":
    main()
