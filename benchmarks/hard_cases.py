"""The field's hard cases at the sizes the docs quote: each case's error and wall time beside
PySPH's on the same measure (PySPH 1.0b2's shipped examples with their default schemes, measured
on this machine with 2 threads: issue 25's figures, quoted where PySPH is not installed).

Runs the shipped configs through sphsim.verify.hard_cases (2 threads; each case's first run
compiles, so each is run once before it is timed unless --cold), prints one table, writes
OUT/hard_cases.csv and each case's figure; --docs copies both into docs/ (the docs' hard-cases
page reads the CSV).

    python benchmarks/hard_cases.py [--quick] [--cases gresho,sedov_2d,...] [--out output/hard_cases] [--docs]

With --cases and --docs, the named cases' rows replace theirs in docs/hard_cases.csv; the others
are kept as they were measured (their load column says when).
"""
import argparse
import csv
import shutil
import time
from pathlib import Path

from sphsim.verify import hard_cases
from machine_load import check_load

DOCS = Path(__file__).resolve().parent.parent / "docs"
# case: (function, sizes the docs quote, quick sizes, keyword arguments)
CASES = {
    "gresho": (hard_cases.gresho, (32, 64, 128), (16,), {}),
    "sedov_2d": (lambda n, out: hard_cases.sedov(2, n, out, t_end=0.1), (64, 104, 128), (32,), {}),
    "noh": (lambda n, out: hard_cases.noh(2, n, out), (64, 100, 128), (32,), {}),
    "sedov": (lambda n, out: hard_cases.sedov(3, n, out, t_end=0.1), (32,), (16,), {}),
    "kelvin_helmholtz": (lambda n, out: hard_cases.kelvin_helmholtz(n, out, t_end=1.5), (64,), (24,), {}),
}
# PySPH 1.0b2 on this machine, 2 threads (issue 25): (case, size, quantity, value, wall s, scheme)
PYSPH = [
    ("gresho", 32, "L1 v_phi", 0.091, 12.3, "CRKSPH, quintic"),
    ("gresho", 64, "L1 v_phi", 0.031, 62.5, "CRKSPH, quintic"),
    ("gresho", 32, "L1 v_phi", 0.073, 8.7, "ADKE"),
    ("gresho", 64, "L1 v_phi", 0.040, 35.0, "ADKE"),
    ("gresho", 32, "L1 v_phi", 0.203, None, "MPM (standard SPH, switches)"),
    ("gresho", 64, "L1 v_phi", 0.144, None, "MPM (standard SPH, switches)"),
    ("noh", 100, "post-shock density", 14.6, 476.0, "CRKSPH (t = 0.6; -8.7%; shock radius +5%)"),
    ("sedov_2d", 104, "shock radius", -0.018, 81.0, "MPM, 10,816 particles (relative error; peak density 81%)"),
]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--cases", help=f"comma-separated subset of {', '.join(CASES)}")
    parser.add_argument("--cold", action="store_true", help="time the first (compiling) run too")
    parser.add_argument("--out", default="output/hard_cases")
    parser.add_argument("--docs", action="store_true", help="copy the CSV and figures into docs/")
    args = parser.parse_args()
    chosen = args.cases.split(",") if args.cases else list(CASES)
    load = check_load("hard_cases.py")
    out = Path(args.out)
    rows = []
    for case in chosen:
        run, sizes, quick_sizes, _ = CASES[case]
        sizes = quick_sizes if args.quick else sizes
        if not args.cold:   # compile (or load numba's cache) outside the timing
            run(quick_sizes[0], out / "warm")
        for n in sizes:
            started = time.perf_counter()
            for r in run(n, out / f"{case}_{n}"):
                rows.append({"case": case, "per_side": n, **{k: r[k] for k in ("quantity", "sph", "exact", "error")},
                             "wall_s": round(time.perf_counter() - started, 2), "load": load["load_1min"]})
            figure = sorted((out / f"{case}_{n}").glob("*.png"))
            if figure:
                shutil.copy(figure[0], out / f"hard_{case}_{n}.png")
    if args.docs and len(chosen) < len(CASES):   # the other cases' rows as they were measured
        with open(DOCS / "hard_cases.csv", newline="") as f:
            kept = [r for r in csv.DictReader(f) if r["case"] not in chosen]
        rows = sorted(kept + rows, key=lambda r: list(CASES).index(r["case"]))
        for r in rows:
            r.update(per_side=int(r["per_side"]), sph=float(r["sph"]), exact=float(r["exact"]),
                     error=float(r["error"]), wall_s=float(r["wall_s"]))
    write(rows, out / "hard_cases.csv")
    report(rows)
    if args.docs:
        shutil.copy(out / "hard_cases.csv", DOCS / "hard_cases.csv")
        for case in chosen:
            n = max(CASES[case][2 if args.quick else 1])
            shutil.copy(out / f"hard_{case}_{n}.png", DOCS / f"hard_{case}.png")


def write(rows, path):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def report(rows):
    print(f"\n{'case':<18} {'per side':>8} {'quantity':<28} {'sphsim':>10} {'exact':>8} {'error':>8} {'wall s':>7}")
    for r in rows:
        print(f"{r['case']:<18} {r['per_side']:>8} {r['quantity']:<28} {r['sph']:>10.4g} {r['exact']:>8.4g} "
              f"{r['error']:>8.2%} {r['wall_s']:>7.1f}")
    print("\nPySPH 1.0b2 on the same measures (issue 25's figures, this machine, 2 threads):")
    for case, n, quantity, value, wall, scheme in PYSPH:
        ours = [r for r in rows if r["case"] == case and r["per_side"] == n and r["quantity"].startswith(quantity)]
        beside = f"   sphsim: {ours[0]['sph']:.4g} in {ours[0]['wall_s']:.1f} s" if ours else ""
        print(f"{case:<10} {n:>4}  {quantity:<20} {value:>8.4g}  {'' if wall is None else f'{wall:.1f} s':>8}  "
              f"{scheme}{beside}")


if __name__ == "__main__":
    main()
