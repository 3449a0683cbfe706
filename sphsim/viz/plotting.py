"""The end-of-run figure: particles coloured by density beside the radial profile vs the exact star.

plot_snapshot returns a matplotlib Figure made without pyplot, so the library never touches
the backend (a notebook's inline figures keep working); draw_snapshot saves it as PNG.
Imported only by the code that draws, so a run without a figure never loads matplotlib.
The numbers the figures show (errors against exact solutions) are in sphsim.analysis.measures.
"""
import numpy as np

from sphsim.analysis.exact import sod_solution, toy_star_density
from sphsim.viz import _figure
from sphsim.viz._figure import save, subplots
from sphsim.analysis.measures import (SHOCK_TUBE_WINDOW, exact_star, profile_error,  # noqa: F401 (re-exported)
                             shock_tube_errors, sod_state, summary_line)


def plot_snapshot(snapshot, scatter=False):
    """The figure of `snapshot` (a path or a sphsim.io.snapshot.Snapshot) as a matplotlib Figure: a star's
    particles and radial profile against the exact star, or a shock tube against the exact
    Riemann solution."""
    if not hasattr(snapshot, "parameters"):
        from sphsim.io.snapshot import read_snapshot

        snapshot = read_snapshot(snapshot)
    if snapshot.parameters.get("scene") == "shock_tube":
        return _shock_tube_figure(snapshot)
    from sphsim.viz import hard_cases

    if snapshot.parameters.get("scene") in hard_cases.SCENES:
        return hard_cases.figure(snapshot)
    from sphsim.viz import stars

    if stars.is_star_under_self_gravity(snapshot.parameters):
        return stars.figure(snapshot)
    return _star_figure(snapshot, scatter)


FIGURE_FORMATS = _figure.FIGURE_FORMATS

# From N = 2000 the end-of-run scatter's markers are at their smallest (2 pt^2 at N >= 2000,
# _particles_panel) and cover one another, so the picture shows whichever particle was drawn last;
# rendering that many particles at 400^2 pixels takes milliseconds.
RENDER_ABOVE = 2000


def draw_snapshot(snapshot, path, scatter=False):
    """Save the figure of `snapshot` to `path` (format from its suffix, PNG when it has none;
    written atomically); returns the path. scatter: the particle scatter at any N (else
    rendered above RENDER_ABOVE)."""
    return save(plot_snapshot(snapshot, scatter), path, dpi=110)


def _star_figure(snapshot, scatter=False):
    """Particles coloured by density (rendered above RENDER_ABOVE) beside the radial profile."""
    x, rho, dim = snapshot.data["x"], snapshot.data["rho"], snapshot.dim
    fig, (left, right) = subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    if dim > 1 and snapshot.n > RENDER_ABOVE and not scatter:   # such a scatter is an overdrawn blob
        from sphsim.viz.figures import render_panel   # numba's import: only where a figure renders

        render_panel(left, snapshot)
    else:
        _particles_panel(left, x, rho, dim)
    _profile_panel(right, x, rho, snapshot)
    kernel = snapshot.parameters.get("kernel.kind", "?")
    fig.suptitle(f"t = {snapshot.time:.4g}   N = {snapshot.n}   {dim}D   kernel: {kernel}")
    return fig


def _shock_tube_figure(snapshot):
    """Density, velocity, pressure and internal energy against the exact Riemann solution."""
    x, d = snapshot.data["x"][0], snapshot.data
    fig, axes = subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    xx = np.linspace(-SHOCK_TUBE_WINDOW, SHOCK_TUBE_WINDOW, 2001)
    exact = sod_solution(xx, snapshot.time, **sod_state(snapshot.parameters)) if snapshot.time > 0 else None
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
    ax.figure.colorbar(points, ax=ax, label="density")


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
