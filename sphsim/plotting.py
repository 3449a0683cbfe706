"""The end-of-run figure: particles coloured by density beside the radial profile vs the exact star.

Imported only by the commands that draw, so a run without a figure never loads matplotlib.
"""
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphsim.analytic import profile_l1_error, toy_star_density  # noqa: E402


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


def draw_snapshot(snapshot, path):
    """Save the two-panel figure of `snapshot` to `path` (PNG, written atomically)."""
    x, rho, dim = snapshot.data["x"], snapshot.data["rho"], snapshot.dim
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    _particles_panel(left, x, rho, dim)
    _profile_panel(right, x, rho, snapshot)
    kernel = snapshot.parameters.get("kernel.kind", "?")
    fig.suptitle(f"t = {snapshot.time:.4g}   N = {snapshot.n}   {dim}D   kernel: {kernel}")
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)
    return path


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
