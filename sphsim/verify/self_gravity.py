"""Stars under their own gravity against exact values: the n = 1 polytrope's relaxed density
profile against Lane-Emden, and the Evrard collapse's energies (total conserved, the start's
potential energy against -(2/3) G M^2 / R), each from its shipped config at a given N.
"""
import csv
import time
from pathlib import Path

import numpy as np

from sphsim.analysis import self_gravity as exact
from sphsim.verify.report import row
from sphsim.viz.plotting import draw_snapshot

CONFIGS = Path(__file__).parents[1] / "configs"


def run_config(name, out, n, overrides=()):
    """Run configs/NAME.yaml with N particles into out/NAME; (summary, wall seconds)."""
    from sphsim.run.simulation import Simulation
    from sphsim.scene.config import load_scene

    started = time.perf_counter()
    folder = Path(out) / name
    scene = load_scene(CONFIGS / f"{name}.yaml", [f"particles.n={n}", f"output.dir={folder}", *overrides])
    summary = Simulation(scene).run(folder, overwrite=True)
    return summary, time.perf_counter() - started


def polytrope_l1(snap, within=0.8):
    """Relative L1 of the density against Lane-Emden over r < within R (r from the centre of mass)."""
    d, p = snap.data, snap.parameters
    centre = (d["m"] * d["x"]).sum(axis=1) / d["m"].sum()
    r = np.sqrt(((d["x"] - centre[:, None]) ** 2).sum(axis=0))
    mass, radius = float(p["exact.mass"]), float(p["exact.radius"])
    return exact.density_l1(r, d["rho"], lambda s: exact.polytrope_density(s, mass, radius), within * radius)


def polytrope(n, out, t_end=None):
    from sphsim.io.snapshot import read_snapshot

    overrides = [] if t_end is None else [f"time.t_end={t_end}", f"output.every={t_end}"]
    summary, wall = run_config("polytrope", out, n, overrides)
    snap = read_snapshot(summary["snapshots"][-1])
    draw_snapshot(snap, Path(out) / "polytrope.png")
    return [row(f"Polytrope n = 1, N = {n}, t = {snap.time:g}", "L1 density r < 0.8 R", polytrope_l1(snap), 0.0, wall)]


def energies(folder):
    """{column: array} of a run's diagnostics.csv."""
    with open(Path(folder) / "diagnostics.csv") as f:
        rows = list(csv.DictReader(f))
    return {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}


def evrard(n, out, t_end=None):
    from sphsim.io.snapshot import read_snapshot

    overrides = [] if t_end is None else [f"time.t_end={t_end}", f"output.every={t_end / 2}"]
    summary, wall = run_config("evrard", out, n, overrides)
    snap = read_snapshot(summary["snapshots"][-1])
    series = energies(Path(out) / "evrard")
    potential = exact.evrard_potential_energy(float(snap.parameters["exact.mass"]),
                                              float(snap.parameters["exact.radius"]),
                                              float(snap.parameters["exact.G"]))
    total = series["total_energy"]
    drift = float(np.max(np.abs(total - total[0])) / abs(total[0]))
    energy_figure(Path(out) / "evrard.png", series, n)
    case = f"Evrard collapse, N = {n}, t = {snap.time:g}"
    return [row(case, "initial potential energy", series["potential_energy"][0], potential, wall),
            row(case, "largest total-energy change / |E0|", drift, 0.0, wall)]


def energy_figure(path, series, n):
    from sphsim.viz._figure import save, subplots

    fig, ax = subplots(figsize=(7, 4.6), constrained_layout=True)
    t = series["time"]
    for key, label in (("kinetic_energy", "kinetic"), ("internal_energy", "thermal"),
                       ("potential_energy", "potential"), ("total_energy", "total")):
        ax.plot(t, series[key], label=label)
    ax.set_xlabel("t (units of sqrt(R^3 / (G M)))")
    ax.set_ylabel("energy (G M^2 / R)")
    ax.set_title(f"Evrard collapse, N = {n}")
    ax.legend(loc="best")
    save(fig, path, dpi=100)


def cases(quick):
    """(name, callable(out) -> rows) at quick or full size."""
    n_poly, n_evrard = (1000, 1000) if quick else (10000, 10000)
    t_poly, t_evrard = (3.0, 1.0) if quick else (None, None)
    return [("polytrope", lambda out: polytrope(n_poly, out, t_poly)),
            ("evrard", lambda out: evrard(n_evrard, out, t_evrard))]
