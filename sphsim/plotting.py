"""The end-of-run figure: particles coloured by density beside the radial profile vs the exact star.

Imported only by the commands that draw, so a run without a figure never loads matplotlib.
"""
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphsim.analytic import profile_l1_error, sod_solution, toy_star_density  # noqa: E402


def exact_star(parameters):
    """(lambda, k, n, R) of the exact star a snapshot's parameters describe, or None."""
    keys = ("exact.lambda", "exact.k", "exact.n", "exact.radius")
    if not all(isinstance(parameters.get(k), (int, float)) for k in keys):
        return None
    return tuple(float(parameters[k]) for k in keys)


def profile_error(snapshot):
    """Relative L1 density error (r < 0.8 R) of a snapshot against its exact star, or None."""
    star = exact_star(snapshot.parameters)
    if star is None:
        return None
    r = np.sqrt(np.sum(snapshot.data["x"] ** 2, axis=0))
    return profile_l1_error(r, snapshot.data["rho"], *star)


SHOCK_TUBE_WINDOW = 0.5   # compared with the exact solution on |x| < 0.5, away from the free ends


def shock_tube_errors(snapshot):
    """Relative L1 errors sum|q - q_exact| / sum|q_exact| of density, velocity, pressure and
    internal energy on |x| < 0.5 against the exact Riemann solution."""
    x, d = snapshot.data["x"][0], snapshot.data
    inside = np.abs(x) < SHOCK_TUBE_WINDOW
    exact = sod_solution(x[inside], snapshot.time, **_sod_state(snapshot.parameters))
    sph = (d["rho"][inside], d["v"][0][inside], d["P"][inside], d["u"][inside])
    return {name: float(np.abs(a - b).sum() / np.abs(b).sum())
            for name, a, b in zip(("density", "velocity", "pressure", "internal energy"), sph, exact)}


def _sod_state(p):
    return dict(rho_l=p["shock_tube.rho_left"], p_l=p["shock_tube.p_left"], rho_r=p["shock_tube.rho_right"],
                p_r=p["shock_tube.p_right"], gamma=p["eos.gamma"] if p["eos.gamma"] != "auto" else 1 + 1 / p["eos.n"])


def summary_line(snapshot):
    """One line comparing a snapshot with its exact solution, or None."""
    if snapshot.parameters.get("scene") == "shock_tube":
        if snapshot.time <= 0:
            return None
        errors = shock_tube_errors(snapshot)
        return "shock tube vs exact Riemann solution, relative L1 (|x| < 0.5): " + \
            ", ".join(f"{k} {v:.2%}" for k, v in errors.items())
    error = profile_error(snapshot)
    if error is None or not np.isfinite(error):
        return None
    return f"density profile vs exact toy star: relative L1 error {error:.3%} (r < 0.8 R)"


# Figure formats by file suffix: the bytes written are those the name promises.
FIGURE_FORMATS = {".png": "png", ".jpg": "jpeg", ".jpeg": "jpeg", ".pdf": "pdf", ".svg": "svg"}


def draw_snapshot(snapshot, path):
    """Save the figure of `snapshot` to `path` (format from its suffix, PNG when it has none;
    written atomically)."""
    path = Path(path)
    fmt = FIGURE_FORMATS.get(path.suffix.lower(), "png" if not path.suffix else None)
    if fmt is None:
        raise ValueError(f"{path}: unknown figure format {path.suffix!r} (use {', '.join(FIGURE_FORMATS)})")
    if snapshot.parameters.get("scene") == "shock_tube":
        fig = _shock_tube_figure(snapshot)
    else:
        fig = _star_figure(snapshot)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=110, format=fmt)
    plt.close(fig)
    os.replace(tmp, path)
    return path


def _star_figure(snapshot):
    """Particles coloured by density beside the radial profile against the exact star."""
    x, rho, dim = snapshot.data["x"], snapshot.data["rho"], snapshot.dim
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    _particles_panel(left, x, rho, dim)
    _profile_panel(right, x, rho, snapshot)
    kernel = snapshot.parameters.get("kernel.kind", "?")
    fig.suptitle(f"t = {snapshot.time:.4g}   N = {snapshot.n}   {dim}D   kernel: {kernel}")
    return fig


def _shock_tube_figure(snapshot):
    """Density, velocity, pressure and internal energy against the exact Riemann solution."""
    x, d = snapshot.data["x"][0], snapshot.data
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    xx = np.linspace(-SHOCK_TUBE_WINDOW, SHOCK_TUBE_WINDOW, 2001)
    exact = sod_solution(xx, snapshot.time, **_sod_state(snapshot.parameters)) if snapshot.time > 0 else None
    errors = shock_tube_errors(snapshot) if snapshot.time > 0 else {}
    sph = (d["rho"], d["v"][0], d["P"], d["u"])
    for n, (ax, name) in enumerate(zip(axes.flat, ("density", "velocity", "pressure", "internal energy"))):
        shown = np.abs(x) < 1.1 * SHOCK_TUBE_WINDOW   # the free ends of the tube are not compared
        ax.plot(x[shown], sph[n][shown], ".", ms=3, label="SPH")
        if exact is not None:
            ax.plot(xx, exact[n], "k-", lw=1.2, label="exact (Toro ch. 4)")
        ax.set_xlim(-SHOCK_TUBE_WINDOW * 1.1, SHOCK_TUBE_WINDOW * 1.1)
        ax.set_xlabel("x")
        ax.set_ylabel(name)
        if name in errors:
            ax.set_title(f"{name}: relative L1 error {errors[name]:.2%}")
        ax.legend(loc="best")
    fig.suptitle(f"Sod shock tube, t = {snapshot.time:.4g}, N = {snapshot.n}, "
                 f"kernel: {snapshot.parameters.get('kernel.kind', '?')}")
    return fig


def _particles_panel(ax, x, rho, dim):
    order = np.argsort(x[2]) if dim == 3 else np.arange(rho.size)
    if dim == 1:
        points = ax.scatter(x[0], rho, c=rho, s=12, cmap="viridis")
        ax.set_xlabel("x")
        ax.set_ylabel("density")
    else:
        size = max(2.0, min(40.0, 4000.0 / max(rho.size, 1)))
        points = ax.scatter(x[0, order], x[1, order], c=rho[order], s=size, cmap="viridis")
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    ax.set_title("particles" + (" (projected along z)" if dim == 3 else ""))
    plt.colorbar(points, ax=ax, label="density")


def _profile_panel(ax, x, rho, snapshot):
    r = np.sqrt(np.sum(x**2, axis=0))
    ax.plot(r, rho, ".", ms=3, alpha=0.6, label="SPH particles")
    star = exact_star(snapshot.parameters)
    if star is not None:
        lam, k, n, radius = star
        rr = np.linspace(0.0, max(radius, r.max()) * 1.02, 400)
        ax.plot(rr, toy_star_density(rr, lam, k, n, radius), "k-", lw=1.5,
                label=f"exact toy star (n = {n:g}, lambda = {lam:.4g})")
        ax.axvline(0.8 * radius, color="0.6", ls=":", lw=1)
        error = profile_error(snapshot)
        ax.text(0.97, 0.95, f"relative L1 error (r < 0.8 R): {error:.2%}", transform=ax.transAxes,
                ha="right", va="top", bbox=dict(fc="white", ec="0.7"))
    ax.set_xlabel("r")
    ax.set_ylabel("density")
    ax.set_title("radial density profile")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="lower left")
