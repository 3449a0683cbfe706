"""The Evrard (1988) collapse at several N: energies against time in one figure, and the rows of
sphsim verify's evrard case (the start's potential energy against -2/3, the largest change of the
total energy) for each N.

    python benchmarks/evrard.py [--n 10000 100000] [--out output/evrard_study] [--docs]
    python benchmarks/evrard.py --from output/evrard_study/n10000 output/evrard_study/n100000 --docs

Runs configs/evrard.yaml at each N (N = 1e5 to t = 3: about 1500 steps, tens of minutes on 2
cores), or, with --from, draws from run folders written before. --docs writes docs/evrard.png.
"""
import argparse
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def run(n, out):
    from sphsim.verify.self_gravity import evrard

    folder = Path(out) / f"n{n}"
    rows = evrard(n, folder)
    for r in rows:
        print(json.dumps(r), flush=True)
    return folder / "evrard"


def draw(folders, path):
    from sphsim.verify.self_gravity import energies
    from sphsim.viz._figure import save, subplots

    fig, ax = subplots(figsize=(8, 5), constrained_layout=True)
    styles = ("-", "--", ":", "-.")
    for folder, style in zip(folders, styles):
        series = energies(folder)
        n = _particles(folder)
        for key, colour in (("kinetic_energy", "C0"), ("internal_energy", "C1"),
                            ("potential_energy", "C2"), ("total_energy", "k")):
            ax.plot(series["time"], series[key], style, color=colour,
                    label=f"{key.split('_')[0]}, N = {n}")
        total = series["total_energy"]
        print(f"N = {n}: largest total-energy change {np.abs(total - total[0]).max() / abs(total[0]):.3%} "
              f"to t = {series['time'][-1]:.3g}")
    ax.set_xlabel("t (units of sqrt(R^3 / (G M)))")
    ax.set_ylabel("energy (G M^2 / R)")
    ax.set_title("Evrard collapse: kinetic, thermal, potential and total energy")
    ax.legend(fontsize=7, ncol=2)
    save(fig, path, dpi=100)


def _particles(folder):
    import sphsim

    first = sorted(Path(folder).glob("snapshot_*.h5"))[0]
    return sphsim.read_snapshot(first).n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="*", default=[10_000, 100_000])
    ap.add_argument("--out", default="output/evrard_study")
    ap.add_argument("--from", dest="folders", nargs="*", default=None)
    ap.add_argument("--docs", action="store_true")
    args = ap.parse_args()
    folders = args.folders if args.folders else [run(n, args.out) for n in args.n]
    draw(folders, ROOT / "docs" / "evrard.png" if args.docs else Path(args.out) / "evrard.png")


if __name__ == "__main__":
    main()
