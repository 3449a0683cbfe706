"""Stars under their own gravity against exact values: the n = 1 polytrope's relaxed density
profile against Lane-Emden, the Evrard collapse's energies (total conserved, the start's
potential energy against -(2/3) G M^2 / R), and two polytropes colliding (energy, momentum, the
mass bound to the remnant), each from its shipped config at a given N.
"""
import csv
from pathlib import Path

import numpy as np

from sphsim.analysis import self_gravity as exact
from sphsim.verify.hard_cases import run_shipped
from sphsim.verify.report import row
from sphsim.viz.plotting import draw_snapshot


def run_config(name, out, n, overrides=()):
    """Run configs/NAME.yaml with N particles into out/NAME; (summary, wall seconds)."""
    return run_shipped(name, out, [f"particles.n={n}", *overrides])


def polytrope_l1(snap, within=0.8):
    """Relative L1 of the density against Lane-Emden over r < within R (r from the centre of mass)."""
    return exact.polytrope_error(snap, within)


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


def bound_mass(snap, iterations=10):
    """The mass bound to the remnant: particles with v^2/2 + u + phi < 0 in the frame of the bound
    particles' centre of mass (phi by the direct sum, or the tree above 5000 particles), iterated
    from the whole system's frame until the bound set stops changing."""
    from sphsim.engine.gravity import Field

    d, p = snap.data, snap.parameters
    method = "direct" if snap.n <= 5000 else "tree"
    field = Field(p["kernel.kind"], float(p["gravity.G"]), float(p["gravity.opening_angle"]), method)
    phi = field(np.ascontiguousarray(d["x"]), d["m"], d["h"], d["ids"]).phi
    bound = np.ones(snap.n, dtype=bool)
    for _ in range(iterations):
        v_cm = (d["m"][bound] * d["v"][:, bound]).sum(axis=1) / d["m"][bound].sum()
        energy = 0.5 * ((d["v"] - v_cm[:, None]) ** 2).sum(axis=0) + d["u"] + phi
        now = energy < 0
        if np.array_equal(now, bound) or not now.any():
            break
        bound = now
    return float(d["m"][bound].sum())


def collision(n, out, t_end=None):
    """configs/collide_self_gravity.yaml with n particles a star: total energy and momentum over
    the run, and the mass bound to the remnant at the end."""
    from sphsim.io.snapshot import read_snapshot

    overrides = [f"star1.n={n}", f"star2.n={n}"] + \
        ([] if t_end is None else [f"time.t_end={t_end}", "collision.relax_time=1"])
    summary, wall = run_shipped("collide_self_gravity", out, overrides)
    snap = read_snapshot(summary["snapshots"][-1])
    series = energies(Path(out) / "collide_self_gravity")
    total = series["total_energy"]
    momentum = max(np.abs(series[f"momentum_{k}"]).max() for k in "xyz")
    star_momentum = 0.5 * float(snap.parameters["collision.speed"]) * float(snap.data["m"].sum()) / 2
    draw_snapshot(snap, Path(out) / "collide_self_gravity.png")
    case = f"Collision under self-gravity, 2 x {n}, t = {snap.time:g}"
    mass = float(snap.data["m"].sum())
    return [row(case, "largest total-energy change / |E0|", float(np.abs(total - total[0]).max() / abs(total[0])), 0.0, wall),
            row(case, "largest |momentum| / one star's", momentum / star_momentum, 0.0, wall),
            row(case, "bound mass / total", bound_mass(snap) / mass, 1.0, wall)]


def cases(quick):
    """(name, callable(out) -> rows) at quick or full size."""
    n_poly, n_evrard, n_collide = (1000, 1000, 300) if quick else (10000, 10000, 2000)
    t_poly, t_evrard, t_collide = (3.0, 1.0, 1.5) if quick else (None, None, None)
    return [("polytrope", lambda out: polytrope(n_poly, out, t_poly)),
            ("evrard", lambda out: evrard(n_evrard, out, t_evrard)),
            ("collide_self_gravity", lambda out: collision(n_collide, out, t_collide))]
