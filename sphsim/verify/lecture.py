"""Verification cases for the lecture's sections 02-03: what its approximations and equations claim.

- `approximation`: the particle estimate and the gradient forms of sphsim.verify.approximation against h
  on a lattice and against particle disorder, for two kernels.
- `collision_1977`: an off-axis collision with the 1977 and the 1982 equations of motion, and
  the drift of total momentum and angular momentum.
- `energy_forms`: the energy error of the u-form and the e-form over the Sod tube at two steps.

Each returns rows in sphsim.verify.report's format and saves its figures.
"""
import math
import time
from pathlib import Path

import numpy as np

from sphsim.verify import approximation as ap
from sphsim.verify.report import record, row
from sphsim.viz._figure import subplots

KERNELS = (("cubic_spline", 1.2), ("gaussian", 1.1))   # (kernel, h / dx); the Gaussian's 5h cut at 5.5 dx
# meets no lattice distance (at 5 dx, pairs on the cut get in or not by round-off, and show)
DISORDERS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5)
FORM_STYLE = dict(direct="C0-o", symmetric_1="C1-s", symmetric_2="C2-^", symmetric_3="C3-v", conservative="C4-d")


def lattice(nside, disorder=0.0, seed=0):
    """nside^2 points of a square lattice filling [0, 1]^2, each moved by up to disorder x dx
    along each axis at random: positions (3, N) and the spacing dx."""
    dx = 1.0 / nside
    g = (np.arange(nside) + 0.5) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    x = np.zeros((3, nside * nside))
    x[0], x[1] = X.ravel(), Y.ravel()
    x[:2] += disorder * dx * np.random.default_rng(seed).uniform(-1.0, 1.0, (2, x.shape[1]))
    return x, dx


def _field(nside, kernel, h_factor, disorder=0.0):
    x, dx = lattice(nside, disorder, seed=1)
    h = h_factor * dx
    nb = ap.neighbours(x, 2, h, kernel)
    m = np.full(x.shape[1], dx * dx)
    inner = np.all((x[:2] > 0.25) & (x[:2] < 0.75), axis=0)   # beyond the support from the edge
    return x, h, nb, m, ap.density(nb, m), inner


def lattice_errors(kernel, h_factor, sides):
    """Interior max errors against h at fixed h/dx: <A>, grad A (every form), grad x."""
    k = 2 * math.pi
    out = dict(h=[], estimate=[], gradient={f: [] for f in ap.GRADIENT_FORMS}, linear=[])
    for nside in sides:
        x, h, nb, m, rho, inner = _field(nside, kernel, h_factor)
        A = np.sin(k * x[0]) * np.cos(k * x[1])
        exact = np.array([k * np.cos(k * x[0]) * np.cos(k * x[1]), -k * np.sin(k * x[0]) * np.sin(k * x[1])])
        out["h"].append(h)
        out["estimate"].append(float(np.abs(ap.estimate(nb, m, rho, A) - A)[inner].max()))
        for form in ap.GRADIENT_FORMS:
            g = ap.gradient(nb, m, rho, A, form)[:2] - exact
            out["gradient"][form].append(float(np.sqrt((g**2).sum(axis=0))[inner].max() / k))
        out["linear"].append(float(np.abs(ap.gradient(nb, m, rho, x[0].copy(), "symmetric_2")[0] - 1)[inner].max()))
    return out


def disorder_errors(kernel, h_factor, nside):
    """Interior mean ``|grad 1| h`` and ``|grad x - e_x|`` of every form against the disorder."""
    out = {f: dict(constant=[], linear=[]) for f in ap.GRADIENT_FORMS}
    for disorder in DISORDERS:
        x, h, nb, m, rho, inner = _field(nside, kernel, h_factor, disorder)
        for form in ap.GRADIENT_FORMS:
            c = ap.gradient(nb, m, rho, np.ones(m.size), form)
            g = ap.gradient(nb, m, rho, x[0].copy(), form)
            g[0] -= 1.0
            out[form]["constant"].append(float(np.sqrt((c**2).sum(axis=0))[inner].mean() * h))
            out[form]["linear"].append(float(np.sqrt((g**2).sum(axis=0))[inner].mean()))
    return out


def approximation(quick, out):
    """Rows and figures of the approximation case."""

    started = time.perf_counter()
    sides, n_dis = ((16, 32, 64), 32) if quick else ((16, 32, 64, 128), 64)
    lat = {k: lattice_errors(k, f, sides) for k, f in KERNELS}
    dis = {k: disorder_errors(k, f, n_dis) for k, f in KERNELS}
    wall = time.perf_counter() - started
    _lattice_figure(lat, Path(out) / "approximation_h.png")
    _disorder_figure(dis, n_dis, Path(out) / "approximation_disorder.png")
    rows = []
    for kernel, h_factor in KERNELS:
        e, h = lat[kernel]["estimate"], lat[kernel]["h"]
        order = math.log(e[-2] / e[-1]) / math.log(h[-2] / h[-1])
        case = f"lattice, {kernel}, h = {h_factor:g} dx"
        rows.append(row(case, "order of <A> error in h", order, 2.0, wall))
        rows.append(row(case, f"<A> error, h = {h[-1]:.3g}", e[-1], 0.0, wall))
        rows.append(row(case, f"grad A error, h = {h[-1]:.3g}", lat[kernel]["gradient"]["direct"][-1], 0.0, wall))
        rows.append(row(case, "grad x error (any form)", lat[kernel]["linear"][-1], 0.0, wall))
        at = DISORDERS.index(0.2)
        for form in ap.GRADIENT_FORMS:
            rows.append(row(f"grad x, 20% disorder, {kernel}", form, dis[kernel][form]["linear"][at], 0.0, wall))
    return rows


def _lattice_figure(lat, path):
    fig, axes = subplots(1, 2, figsize=(10, 4), constrained_layout=True, sharey=True)
    for ax, (kernel, h_factor) in zip(axes, KERNELS):
        d = lat[kernel]
        h = np.array(d["h"])
        ax.loglog(h, d["estimate"], "k-o", label=r"$\langle A\rangle$, $A = \sin 2\pi x \cos 2\pi y$")
        ax.loglog(h, d["gradient"]["direct"], "C0-s", label=r"$\nabla A$ (all five forms coincide)")
        ax.loglog(h, d["linear"], "C3--^", label=r"$\nabla x$ (all forms)")
        ax.loglog(h, d["estimate"][0] * (h / h[0]) ** 2, "k:", lw=1, label=r"$\propto h^2$")
        ax.set_xlabel("h")
        ax.set_title(f"{kernel}, h = {h_factor:g} dx, lattice interior")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("max error")
    axes[0].legend(fontsize=8)
    fig.savefig(path, dpi=100)


def _disorder_figure(dis, nside, path):
    fig, axes = subplots(2, 2, figsize=(10, 8.5), constrained_layout=True, sharex=True)
    floor = 1e-17   # exact zeros drawn on the axis floor
    for col, (kernel, _) in enumerate(KERNELS):
        for row_, field, ylabel in ((0, "constant", r"mean $|\nabla 1|\, h$"),
                                    (1, "linear", r"mean $|\nabla x - e_x|$")):
            ax = axes[row_, col]
            for form in ap.GRADIENT_FORMS:
                values = np.maximum(dis[kernel][form][field], floor)
                ax.semilogy(DISORDERS, values, FORM_STYLE[form], ms=4, label=ap.LABELS[form])
            ax.set_ylabel(ylabel)
            ax.set_title(f"{kernel}: grad of {'A = 1' if field == 'constant' else 'A = x'}, {nside}$^2$ particles")
            ax.grid(True, which="both", alpha=0.3)
        axes[1, col].set_xlabel("disorder (max displacement / lattice spacing)")
    for ax in axes[0]:
        ax.text(0.12, 0.1, "symmetric_1, symmetric_2: exactly 0 (drawn at 1e-17)", fontsize=8,
                transform=ax.transAxes)
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8)
    fig.savefig(path, dpi=100)


def _conserved(sim):
    """(t, |P - P0| / sum m|v|, |L - L0| / |L0|) after every step of a run to its end."""
    from sphsim.run.simulation import diagnostics

    def measure(S):
        d = diagnostics(S, sim.forces)
        return d["momentum_x"], d["momentum_y"], d["angular_momentum_z"]


    t, values = record(sim, measure)
    scale = float(np.sum(sim.state.m * np.abs(sim.state.v).sum(axis=0)))
    dp = np.hypot(values[:, 0] - values[0, 0], values[:, 1] - values[0, 1]) / scale
    return t, dp, np.abs(values[:, 2] - values[0, 2]) / abs(values[0, 2])


def collision_1977(quick, out):
    """Off-axis collision (speed 2, impact parameter 0.4, nu = 0, viscosity, mutual gravity) with
    the 1982 and the 1977 equations of motion: momentum and angular momentum drift."""
    from sphsim.run.simulation import Simulation
    from sphsim.scene.config import load_scene

    sizes = ["star1.n=100", "star2.n=25", "collision.relax_time=3"] if quick else \
        ["star1.n=400", "star2.n=100", "collision.relax_time=10"]
    config = Path(__file__).parents[1] / "configs" / "collide.yaml"
    rows, curves = [], {}
    for effect in ("pressure", "pressure_1977"):
        started = time.perf_counter()
        sim = Simulation(load_scene(config, sizes + [
            f"effects=[{effect}, mutual_gravity, viscosity]", "collision.speed=2",
            "collision.impact_parameter=0.4", "time.t_end=3", "output.every=3"]))
        curves[effect] = _conserved(sim)
        wall = time.perf_counter() - started
        case = f"collision, {effect}, N = {sim.state.m.size}"
        rows.append(row(case, "max |P - P0| / sum m|v|", curves[effect][1].max(), 0.0, wall))
        rows.append(row(case, "max |L - L0| / |L0|", curves[effect][2].max(), 0.0, wall))
    _drift_figure(curves, Path(out) / "collision_1977.png")
    return rows


def _drift_figure(curves, path):
    fig, axes = subplots(1, 2, figsize=(10, 3.8), constrained_layout=True, sharey=True)
    names = dict(pressure="1982: $-\\sum m_j (P_i/\\rho_i^2 + P_j/\\rho_j^2) \\nabla W$",
                 pressure_1977="1977: $-(1/\\rho_i) \\sum (m_j/\\rho_j) P_j \\nabla W$")
    for effect, (t, dp, dl) in curves.items():
        axes[0].semilogy(t[1:], np.maximum.accumulate(dp[1:]), label=names[effect])
        axes[1].semilogy(t[1:], np.maximum.accumulate(dl[1:]), label=names[effect])
    axes[0].set_ylabel(r"$|P - P_0| / \sum m|v|$, largest so far")
    axes[1].set_ylabel(r"$|L - L_0| / |L_0|$, largest so far")
    for ax, title in zip(axes, ("total momentum", "angular momentum")):
        ax.set_xlabel("t")
        ax.set_title(f"off-axis collision, nu = 0: {title}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8, loc="center right")
    fig.savefig(path, dpi=100)


def energy_forms(quick, out):
    """Sod tube, fixed dt and dt/2, u-form against e-form: total energy error over time, and
    the L1 errors at t = 0.2."""
    from sphsim.analysis.measures import shock_tube_errors
    from sphsim.run.simulation import Simulation, diagnostics
    from sphsim.scene.config import load_scene

    n_left = 200 if quick else 400
    config = Path(__file__).parents[1] / "configs" / "sod.yaml"
    rows, curves = [], {}
    for form in ("internal", "total"):
        for dt in (0.002, 0.001):
            started = time.perf_counter()
            sim = Simulation(load_scene(config, [f"shock_tube.n_left={n_left}", f"energy.form={form}",
                                                 f"time.dt={dt}", "output.every=0.2"]))
            t, E = record(sim, lambda S: diagnostics(S, sim.forces)["total_energy"])
            curves[form, dt] = t, np.abs(E - E[0]) / abs(E[0])
            wall = time.perf_counter() - started
            case = f"Sod N_left={n_left}, {'u' if form == 'internal' else 'e'}-form, dt={dt:g}"
            rows.append(row(case, "max |E - E0| / E0", curves[form, dt][1].max(), 0.0, wall))
            if dt == 0.001:
                rows.append(row(case, "L1 density error", shock_tube_errors(_snapshot(sim))["density"], 0.0, wall))
    _energy_figure(curves, n_left, Path(out) / "energy_forms.png")
    return rows


def _snapshot(sim):
    from sphsim.io.snapshot import Snapshot

    S = sim.state
    return Snapshot(time=sim.time, step=sim.step, dim=sim.scene.dim, parameters=sim.parameters(),
                    schedule={}, data={k: getattr(S, k) for k in S._fields})


def _energy_figure(curves, n_left, path):
    fig, ax = subplots(figsize=(6.4, 4), constrained_layout=True)
    styles = {("internal", 0.002): "C0-", ("internal", 0.001): "C0--", ("total", 0.002): "C3-",
              ("total", 0.001): "C3--"}
    for (form, dt), (t, err) in curves.items():
        label = f"{'u' if form == 'internal' else 'e = v$^2$/2 + u'}, dt = {dt:g}"
        ax.semilogy(t[1:], np.maximum.accumulate(err[1:]), styles[form, dt], label=label)
    ax.set_xlabel("t")
    ax.set_ylabel(r"$|E - E_0| / E_0$, largest so far")
    ax.set_title(f"Sod tube, N_left = {n_left}: energy error of the u- and e-forms")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=100)


def cases(quick):
    """(name, callable(out) -> rows) of the lecture's cases, for sphsim.verify.cases.cases."""
    return [("approximation", lambda out: approximation(quick, out)),
            ("collision_1977", lambda out: collision_1977(quick, out)),
            ("energy_forms", lambda out: energy_forms(quick, out))]
