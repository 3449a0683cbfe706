"""Time per step against N (1e3 to 1e6) on 1 and 2 threads, with an O(N^2) brute force for contrast.

Same case as throughput.py (the C reference's: 2D or 3D uniform box, cubic spline, density +
pressure force). Fits the exponent of time ~ N^p, prints a table and the 2-thread speed-up, and
draws a log-log plot (docs/scaling.png by default).

    python benchmarks/scaling.py [--dim 2] [--plot docs/scaling.png]
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from throughput import reference_case, run_sphsim  # noqa: E402
from machine_load import check_load  # noqa: E402

SIZES = [1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000]
BRUTE_SIZES = [1_000, 2_000, 4_000, 8_000]


def brute_force_step(dim, n, neighbours):
    """Density and pressure force by all pairs in NumPy (row blocks to bound memory)."""
    x, h = reference_case(dim, n, neighbours)
    x = x[:dim]
    m = 1.0 / n
    sigma = {2: 10.0 / (7.0 * np.pi), 3: 1.0 / np.pi}[dim] / h**dim
    started = time.perf_counter()
    rho = np.empty(n)
    for lo in range(0, n, 1000):
        q = np.sqrt(((x[:, lo:lo + 1000, None] - x[:, None, :]) ** 2).sum(axis=0)) / h
        w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
        rho[lo:lo + 1000] = m * sigma * w.sum(axis=1)
    pr2 = 0.1 * rho**2 / rho**2
    acc = np.empty_like(x)
    for lo in range(0, n, 1000):
        dx = x[:, lo:lo + 1000, None] - x[:, None, :]
        q = np.sqrt((dx**2).sum(axis=0)) / h
        g = np.where(q < 1, -3 + 2.25 * q, np.where(q < 2, -0.75 * (2 - q) ** 2 / np.maximum(q, 1e-300), 0.0))
        acc[:, lo:lo + 1000] = -(m * (pr2[lo:lo + 1000, None] + pr2[None, :]) * sigma * g / h**2 * dx).sum(axis=2)
    return time.perf_counter() - started


def fit_exponent(ns, times):
    return float(np.polyfit(np.log(ns), np.log(times), 1)[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dim", type=int, default=2)
    parser.add_argument("--neighbours", type=float, default=None, help="default 31 (2D), 57 (3D)")
    parser.add_argument("--max-n", type=int, default=1_000_000)
    parser.add_argument("--plot", default=str(Path(__file__).resolve().parents[1] / "docs" / "scaling.png"))
    args = parser.parse_args()
    load = check_load("scaling.py")   # before anything is timed
    ngb = args.neighbours or {2: 31.0, 3: 57.0}[args.dim]
    sizes = [n for n in SIZES if n <= args.max_n]
    results = {}
    for threads in (1, 2):
        for n in sizes:
            steps = max(3, min(50, int(2e6 / n)))
            row = dict(run_sphsim(args.dim, n, ngb, steps, threads, ["pressure"]), **load)
            results[(threads, n)] = row["time_per_step_s"]
            print(json.dumps(row), flush=True)
    brute = {n: brute_force_step(args.dim, n, ngb) for n in BRUTE_SIZES}
    print(f"\n{args.dim}D uniform box, cubic spline, ~{ngb:g} neighbours, density + pressure force")
    print(f"{'N':>9} {'1 thread ms':>12} {'2 threads ms':>13} {'speed-up':>9}")
    for n in sizes:
        t1, t2 = results[(1, n)], results[(2, n)]
        print(f"{n:>9} {1e3 * t1:>12.3f} {1e3 * t2:>13.3f} {t1 / t2:>9.2f}")
    for threads in (1, 2):
        print(f"fitted exponent, {threads} thread(s), N = {sizes[0]:g}..{sizes[-1]:g}: "
              f"time ~ N^{fit_exponent(sizes, [results[(threads, n)] for n in sizes]):.3f}")
    print("brute force O(N^2) NumPy: " + ", ".join(f"N = {n}: {1e3 * t:.0f} ms" for n, t in brute.items())
          + f" (exponent {fit_exponent(list(brute), list(brute.values())):.2f})")
    draw(sizes, results, brute, args.dim, ngb, args.plot)


def draw(sizes, results, brute, dim, ngb, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
    for threads, marker in ((1, "o-"), (2, "s-")):
        ax.loglog(sizes, [results[(threads, n)] for n in sizes], marker, label=f"sphsim, {threads} thread(s)")
    ns = np.array(list(brute))
    ax.loglog(ns, list(brute.values()), "^-", color="0.4", label="brute force O(N^2), NumPy")
    ref = results[(1, sizes[0])] * np.array(sizes) / sizes[0]
    ax.loglog(sizes, ref, ":", color="0.6", label="slope 1")
    ax.set_xlabel("N particles")
    ax.set_ylabel("time per step [s]")
    ax.set_title(f"{dim}D, cubic spline, ~{ngb:g} neighbours, density + pressure")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=110)
    print(f"plot: {path}")


if __name__ == "__main__":
    main()
