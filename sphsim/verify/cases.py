"""Verification cases: SPH against exact solutions, each with its error, wall time and a figure.

Every case returns rows (case, quantity, SPH value, exact value, relative error, wall seconds)
and saves a PNG. `quick` sizes keep the whole set to tens of seconds on 2 cores.
"""
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from sphsim.analysis import exact as analytic
from sphsim.verify.report import format_table, record, row, write_table  # noqa: F401 (re-exported)
from sphsim.analysis.measures import crossing_period, homologous_slope, mode_measure
from sphsim.run.simulation import Simulation
from sphsim.scene.config import scene_from_dict
from sphsim.scene.registry import derive
from sphsim.verify.hard_cases import cases as hard_cases
from sphsim.verify.self_gravity import cases as star_cases
from sphsim.verify.lecture import cases as lecture_cases
from sphsim.viz._figure import subplots


def knob_effects(effects, knobs):
    """The case's effects, with variable_h added when the knobs ask for variable smoothing lengths."""
    return list(effects) + (["variable_h"] if (knobs or {}).get("variable_h") else [])


def knob_sections(knobs):
    """Scene sections for the accuracy knobs: kernel, h as a factor of the auto rule, Courant factor."""
    knobs = knobs or {}
    return dict(kernel={"kind": knobs.get("kernel", "truncated_gaussian"), "h_factor": knobs.get("h_factor", 1.0)},
                time={"dt": "auto", "cfl": knobs.get("cfl", 0.3)})


def relaxed_star(dim, n, relax_time=15.0, kernel="truncated_gaussian", knobs=None, **extra):
    """Scene sections for a toy star (M = 2, R = 0.75, k = 0.1, n = 1) relaxed before t = 0."""
    sections = dict(dim=dim, particles={"n": n}, initial={"relax_time": relax_time, "relax_nu": 1.0},
                    **knob_sections({"kernel": kernel, **(knobs or {})}))
    if "time" in extra:
        extra = {**extra, "time": {**sections["time"], **extra["time"]}}
    return {**sections, **extra}


def time_series_figure(path, t, sph, exact, sph_label, exact_label, ylabel, title):
    """SPH against the exact curve over time, saved as PNG."""
    fig, ax = subplots(figsize=(6.4, 3.8), constrained_layout=True)
    ax.plot(t, sph, label=sph_label)
    ax.plot(t, exact, "k--", lw=1, label=exact_label)
    ax.set_xlabel("t")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="lower left")
    fig.savefig(path, dpi=100)


def zero_crossing_period(t, a):
    """Period of an oscillation sampled every step, from its zero crossings (linear)."""
    return crossing_period(t, a, cubic=False)


# -- cases ----------------------------------------------------------------------------------------

def static_profile(dim, n, out, knobs=None):
    """The damped collapse settles into rho = lambda/(4k) (R^2 - r^2): relative L1 error."""
    started = time.perf_counter()
    sections = knob_sections(knobs)
    sections["time"].update(t_end=20.0)
    effects = knob_effects(["pressure", "toy_gravity", "damping"], knobs)
    sim = Simulation(scene_from_dict(dict(dim=dim, particles={"n": n}, output={"every": 20.0},
                                          effects=effects, **sections)))
    S = sim.run_to_end()
    r = np.sqrt((S.x**2).sum(axis=0))
    error = analytic.profile_l1_error(r, S.rho, sim.derived.lam, 0.1, 1.0, sim.derived.radius)
    wall = time.perf_counter() - started
    from sphsim.io.snapshot import Snapshot
    from sphsim.viz.plotting import draw_snapshot

    snap = Snapshot(time=sim.time, step=sim.step, dim=dim, parameters=sim.parameters(), schedule={},
                    data={k: getattr(S, k) for k in S._fields})
    draw_snapshot(snap, Path(out) / f"static_profile_{dim}d.png")
    return [row(f"static star {dim}D, N = {n}", "L1 density error", error, 0.0, wall)]


def linear_mode(m, n, out, periods=4.0, amplitude=0.02, knobs=None):
    """1D star (gamma = 2), nu = 0, given v = amplitude P'_{m+1}(x/R): its frequency."""
    started = time.perf_counter()
    probe = derive(scene_from_dict(relaxed_star(1, n, relax_time=0.0)))
    lam, radius = probe.lam, probe.radius
    omega = analytic.mode_frequency(lam, 2.0, m)
    sim = Simulation(scene_from_dict(relaxed_star(
        1, n, knobs=knobs, effects=knob_effects(["pressure", "toy_gravity"], knobs),
        perturbation={"kind": "mode", "mode": m, "amplitude": amplitude},
        damping={"nu": 0.0}, time={"dt": "auto", "t_end": periods * 2 * math.pi / omega},
        output={"every": periods * 2 * math.pi / omega})))
    t, a = record(sim, mode_measure(m, radius))
    measured = 2 * math.pi / zero_crossing_period(t, a)
    wall = time.perf_counter() - started
    time_series_figure(Path(out) / f"mode_{m}.png", t, a, a[0] * np.cos(omega * t),
                       "SPH: velocity projected on the mode", f"exact frequency omega = {omega:.4f}",
                       "mode amplitude", f"1D mode m = {m}, N = {n}: omega SPH {measured:.4f} vs exact {omega:.4f}")
    return [row(f"1D linear mode m = {m}, N = {n}", "omega", measured, omega, wall)]


def homologous(dim, n, out, a0, periods, case, knobs=None):
    """Star given v = a0 x, nu = 0: ``A(t) = sum m x.v / sum m |x|^2`` against the H, C, A equations."""
    started = time.perf_counter()
    probe = derive(scene_from_dict(relaxed_star(dim, n, relax_time=0.0)))
    lam, radius = probe.lam, probe.radius
    omega = analytic.breathing_frequency(lam, 2.0, dim)
    t_end = periods * 2 * math.pi / omega
    sim = Simulation(scene_from_dict(relaxed_star(
        dim, n, knobs=knobs, effects=knob_effects(["pressure", "toy_gravity"], knobs),
        perturbation={"kind": "homologous", "amplitude": a0},
        damping={"nu": 0.0}, time={"dt": "auto", "t_end": t_end}, output={"every": t_end})))
    t, a = record(sim, homologous_slope)
    H, C, A = analytic.homologous_solution(t, lam, 0.1, 1.0, dim, radius, a0)
    wall = time.perf_counter() - started
    rows = [row(case, "max |A - A_exact| / a0", float(np.abs(a - A).max() / a0), 0.0, wall)]
    period_sph, period_exact = zero_crossing_period(t, a), zero_crossing_period(t, A)
    if dim == 2:
        period_exact = math.pi / math.sqrt(lam)   # exact at every amplitude when (gamma - 1) d = 2
    rows.append(row(case, "period", period_sph, period_exact, wall))
    time_series_figure(Path(out) / f"homologous_{dim}d.png", t, a, A, "SPH: A = sum m x.v / sum m x^2",
                       "exact (H, C, A equations)", "A(t)",
                       f"{case}: period SPH {period_sph:.4f}, exact {period_exact:.4f}")
    return rows


def shock_tube(n_left, out, knobs=None):
    """Sod at t = 0.2: relative L1 errors of density, velocity, pressure, internal energy."""
    from sphsim.analysis.measures import shock_tube_errors
    from sphsim.io.snapshot import read_snapshot
    from sphsim.scene.config import load_scene
    from sphsim.viz.plotting import draw_snapshot

    started = time.perf_counter()
    config = Path(__file__).parents[1] / "configs" / "sod.yaml"
    knobs = knobs or {}
    scene = load_scene(config, [f"shock_tube.n_left={n_left}", f"output.dir={out}/sod", "output.every=0.2",
                                f"kernel.h_factor={knobs.get('h_factor', 1.0)}",
                                f"kernel.kind={knobs.get('kernel', 'cubic_spline')}",
                                f"time.cfl={knobs.get('cfl', 0.3)}",
                                f"energy.form={knobs.get('energy_form', 'internal')}"])
    if knobs.get("variable_h"):
        scene = replace(scene, effects=tuple(knob_effects(scene.effects, knobs)))
    sim = Simulation(scene)
    summary = sim.run(Path(out) / "sod", overwrite=True)
    wall = time.perf_counter() - started
    snap = read_snapshot(summary["snapshots"][-1])
    draw_snapshot(snap, Path(out) / "sod.png")
    return [row(f"Sod shock tube, t = 0.2, N = {snap.n}", f"L1 {name} error", e, 0.0, wall)
            for name, e in shock_tube_errors(snap).items()]


def cases(quick, knobs=None):
    """(name, callable(out) -> rows) for every verification case at quick or full size, with the
    accuracy knobs (kernel, h_factor, cfl, variable_h) where given; the lecture's cases
    (sphsim.verify.lecture) and the hard cases (sphsim.verify.hard_cases: their shipped configs
    hold their settings) take no knobs."""
    n1, n2, n3 = (100, 400, 500) if quick else (400, 1600, 4000)
    nm, n_sod = (100, 200) if quick else (400, 800)
    return [
        ("static_1d", lambda out: static_profile(1, n1, out, knobs)),
        ("static_2d", lambda out: static_profile(2, n2, out, knobs)),
        ("static_3d", lambda out: static_profile(3, n3, out, knobs)),
        *[(f"mode_{m}", lambda out, m=m: linear_mode(m, nm, out, knobs=knobs)) for m in (1, 2, 3)],
        ("homologous_1d", lambda out: homologous(1, nm, out, 0.3, 3.0, f"1D homologous, N = {nm}", knobs)),
        ("breathing_2d", lambda out: homologous(2, n2, out, 0.5, 3.0, f"2D breathing, N = {n2}", knobs)),
        ("sod", lambda out: shock_tube(n_sod, out, knobs)),
        *lecture_cases(quick),
        *hard_cases(quick),
        *star_cases(quick),
    ]


def run_all(out, quick=True, only=None, knobs=None, on_case=None):
    """Run every case (or those named in `only`) writing figures into `out`; all rows.

    on_case(k, total, name, seconds) is called before each case (seconds None) and after it
    (its wall time): the CLI's progress, a line per case of a job that takes minutes."""
    Path(out).mkdir(parents=True, exist_ok=True)
    chosen = [(name, case) for name, case in cases(quick, knobs) if not only or name in only]
    rows = []
    for k, (name, case) in enumerate(chosen, start=1):
        if on_case is not None:
            on_case(k, len(chosen), name, None)
        started = time.perf_counter()
        rows += case(out)
        if on_case is not None:
            on_case(k, len(chosen), name, time.perf_counter() - started)
    return rows
