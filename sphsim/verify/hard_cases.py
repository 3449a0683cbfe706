"""The field's hard cases against their exact solutions: the Gresho-Chan vortex, the Sedov-Taylor
blast and the Noh implosion, each run from its shipped config at a given `particles.per_side`;
and the Kelvin-Helmholtz mode's growth against linear theory (the paper's reference curve is a
figure only: sphsim.analysis.kelvin_helmholtz).

Each returns rows (sphsim.verify.report.row) and saves a PNG of its profile beside the exact one.
"""
import time
from pathlib import Path

import numpy as np

from sphsim.analysis.exact import adiabatic_index
from sphsim.analysis.gresho import gresho_l1
from sphsim.analysis.profiles import noh_shock, sedov_density_error, sedov_shock
from sphsim.verify.report import row
from sphsim.viz.plotting import draw_snapshot

CONFIGS = Path(__file__).parents[1] / "configs"


def run_shipped(name, out, overrides=()):
    """Run configs/NAME.yaml with `overrides` into out/NAME; (its run summary, wall seconds)."""
    from sphsim.run.simulation import Simulation
    from sphsim.scene.config import load_scene

    started = time.perf_counter()
    folder = Path(out) / name
    scene = load_scene(CONFIGS / f"{name}.yaml", [f"output.dir={folder}", *overrides])
    summary = Simulation(scene).run(folder, overwrite=True)
    return summary, time.perf_counter() - started


def run_config(name, out, per_side, overrides=()):
    """Run configs/NAME.yaml at `per_side` into out/NAME; (its last snapshot, wall seconds)."""
    from sphsim.io.snapshot import read_snapshot

    summary, wall = run_shipped(name, out, [f"particles.per_side={per_side}", *overrides])
    return read_snapshot(summary["snapshots"][-1]), wall


def _radius(snap, centre=None):
    x = snap.data["x"][:snap.dim].T   # the scene's positions (Coordinates are in GADGET's box)
    if centre is not None:
        x = x - np.asarray(centre)
    return np.sqrt((x ** 2).sum(axis=1))


def _gamma(snap):
    return adiabatic_index(snap.parameters["eos.gamma"], float(snap.parameters["eos.n"]))


def gresho(per_side, out, t_end=1.0):
    """L1 of v_phi over r < 0.5 at t_end (the exact flow is the start)."""
    snap, wall = run_config("gresho", out, per_side, [f"time.t_end={t_end}", f"output.every={t_end}"])
    x, v = snap.data["x"].T, snap.data["v"].T
    error = gresho_l1(x[:, 0], x[:, 1], v[:, 0], v[:, 1], box=(1.0, 1.0))
    name = f"Gresho vortex, {per_side}^2, t = {snap.time:g}"
    draw_snapshot(snap, Path(out) / "gresho.png")
    return [row(name, "L1 v_phi", error, 0.0, wall)]


def sedov(dim, per_side, out, t_end=None):
    """Shock radius (the densest shell) against R(t), and the L1 density error behind it."""
    name = "sedov" if dim == 3 else "sedov_2d"
    overrides = [] if t_end is None else [f"time.t_end={t_end}", f"output.every={t_end}"]
    snap, wall = run_config(name, out, per_side, overrides)
    gamma, energy = _gamma(snap), float(snap.parameters["sedov.energy"])
    r, rho = _radius(snap), snap.data["rho"]
    measured, radius = sedov_shock(r, rho, snap.time, energy, gamma, dim, 1.0 / per_side)
    l1 = sedov_density_error(r, rho, snap.time, energy, gamma, dim)
    case = f"Sedov {dim}D, {per_side}^{dim}, t = {snap.time:g}"
    draw_snapshot(snap, Path(out) / f"{name}.png")
    return [row(case, "shock radius", measured, radius, wall), row(case, "L1 density behind shock", l1, 0.0, wall)]


def noh(dim, per_side, out, t_end=None):
    """Post-shock density (between 1/4 and 3/4 of the shock radius: outside the wall-heated
    centre) against ((gamma + 1)/(gamma - 1))^d, and the shock radius against (gamma - 1) t / 2."""
    name = "noh" if dim == 2 else "noh_3d"
    overrides = [] if t_end is None else [f"time.t_end={t_end}", f"output.every={t_end}"]
    snap, wall = run_config(name, out, per_side, overrides)
    post, jump, front, radius = noh_shock(_radius(snap), snap.data["rho"], snap.time, _gamma(snap), dim, 2.0 / per_side)
    case = f"Noh {dim}D, {per_side}^{dim}, t = {snap.time:g}"
    draw_snapshot(snap, Path(out) / f"{name}.png")
    return [row(case, "post-shock density", post, jump, wall), row(case, "shock radius", front, radius, wall)]


def kelvin_helmholtz(per_side, out, t_end=1.5, conductivity=True):
    """The seeded mode's amplitude (McNally et al. 2012's measure) every 0.1 in time, its growth
    rate over 0.2 <= t <= 0.8 against linear theory, and the density map at the end."""
    from sphsim.analysis.kelvin_helmholtz import kh_linear_growth_rate, kh_mode_amplitude
    from sphsim.io.snapshot import read_snapshot

    effects = ["pressure", "viscosity_switch", "energy", "variable_h"] + (["conductivity"] if conductivity else [])
    name = "kelvin_helmholtz" if conductivity else "kelvin_helmholtz_no_conductivity"
    started = time.perf_counter()
    folder = Path(out) / name
    from sphsim.run.simulation import Simulation
    from sphsim.scene.config import load_scene

    scene = load_scene(CONFIGS / "kelvin_helmholtz.yaml", [f"particles.per_side={per_side}", f"time.t_end={t_end}",
                                                          f"output.dir={folder}", f"effects=[{', '.join(effects)}]"])
    summary = Simulation(scene).run(folder, overwrite=True)
    wall = time.perf_counter() - started
    snaps = [read_snapshot(p) for p in summary["snapshots"]]
    t = np.array([s.time for s in snaps])
    amplitude = np.array([kh_mode_amplitude(s.data["x"][0], s.data["x"][1], s.data["v"][1], s.data["m"] / s.data["rho"])
                          for s in snaps])
    linear = (t >= 0.5) & (t <= 1.0)   # after the seed's adjustment to the growing eigenmode (~0.4)
    rate = float(np.polyfit(t[linear], np.log(amplitude[linear]), 1)[0])
    theory = kh_linear_growth_rate()
    _amplitude_figure(Path(out) / f"{name}.png", snaps[-1], t, amplitude, theory, per_side)
    case = f"Kelvin-Helmholtz, {per_side} a side{'' if conductivity else ', no conductivity'}"
    return [row(case, "growth rate 0.5 < t < 1", rate, theory, wall),
            row(case, f"mode amplitude at t = {t[-1]:g}", float(amplitude[-1]), 0.0, wall)]


def _amplitude_figure(path, snap, t, amplitude, theory, per_side):
    from sphsim.viz._figure import subplots
    from sphsim.viz.figures import render_panel

    fig, (left, right) = subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    render_panel(left, snap)
    right.semilogy(t, amplitude, "o-", ms=3, label=f"SPH, {per_side} a side")
    right.semilogy(t, np.minimum(0.01 * np.exp(theory * t), 0.2), "k--", lw=1,
                   label=f"linear theory, growth rate {theory:.3f} (capped)")
    right.set_xlabel("t")
    right.set_ylabel("mode amplitude M (McNally et al. 2012)")
    right.set_title("seeded mode")
    right.legend(loc="lower right")
    fig.suptitle(f"Kelvin-Helmholtz, t = {snap.time:.3g}, N = {snap.n}")
    fig.savefig(path, dpi=100)


def cases(quick):
    """(name, callable(out) -> rows) of the hard cases, at quick or full size."""
    gresho_n, sedov_2d, sedov_3d, noh_2d, noh_3d = (24, 48, 16, 48, 24) if quick else (64, 128, 64, 128, 48)
    t_sedov = 0.05 if quick else None   # quick: the shock at 0.26 (2D), 0.35 (3D) of the box
    return [("gresho", lambda out: gresho(gresho_n, out)),
            ("sedov_2d", lambda out: sedov(2, sedov_2d, out, t_end=t_sedov)),
            ("sedov", lambda out: sedov(3, sedov_3d, out, t_end=t_sedov)),
            ("noh", lambda out: noh(2, noh_2d, out)),
            ("noh_3d", lambda out: noh(3, noh_3d, out)),
            ("kelvin_helmholtz", lambda out: kelvin_helmholtz(32 if quick else 128, out))]
