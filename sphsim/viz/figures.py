"""Figures built on sphsim.render, and a run's diagnostics over time. Each returns a matplotlib
Figure and leaves the backend alone (the CLI picks one; a notebook keeps its own).

- render_figure(snapshot): the rendered field; for a toy star also the map of the rendered
  density minus the exact star's, so a student sees where the SPH star departs from theory.
- render_panel(ax, snapshot): the rendered density on one axes (the end-of-run figure uses it
  in place of the particle scatter above plotting.RENDER_ABOVE particles).
- diagnostics_figure(folder): energies and the relative drift of the total, momentum and
  angular momentum, and the time step, from the run's diagnostics.csv.
"""
from pathlib import Path

import numpy as np

from sphsim.analysis.exact import toy_star_density
from sphsim.analysis.measures import exact_star
from sphsim.run.diagnostics import read_diagnostics
from sphsim.viz._figure import subplots
from sphsim.viz.rendering import render

PIXELS = 400
LABELS = {"density": "density", "u": "internal energy", "P": "pressure", "speed": "speed",
          "h": "smoothing length"}


def exact_image(star, dim, X, Y, centre=(0.0, 0.0)):
    """The exact star at pixel centres: rho(r) in 2D, the column int rho dz in 3D."""
    radius = star[-1]
    R = np.hypot(X - centre[0], Y - centre[1])
    if dim == 2:
        return toy_star_density(R, *star)
    half = np.sqrt(np.clip(radius**2 - R**2, 0.0, None))
    nodes, weights = np.polynomial.legendre.leggauss(64)
    z = half[..., None] * nodes
    return half * np.sum(weights * toy_star_density(np.sqrt(R[..., None] ** 2 + z**2), *star), axis=-1)


def pixel_centres(extent, shape):
    ny, nx = shape
    xmin, xmax, ymin, ymax = extent
    return np.meshgrid(xmin + (np.arange(nx) + 0.5) * (xmax - xmin) / nx,
                       ymin + (np.arange(ny) + 0.5) * (ymax - ymin) / ny)


def render_panel(ax, snapshot, quantity="density", pixels=PIXELS, extent=None, **imshow):
    """Draw the rendered `quantity` on ax with a colour bar; returns (image, extent)."""
    image, extent = render(snapshot, quantity, pixels=pixels, extent=extent)
    shown = ax.imshow(image, origin="lower", extent=extent, cmap=imshow.pop("cmap", "viridis"),
                      interpolation="nearest", **imshow)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    column = snapshot.dim == 3
    name = LABELS.get(quantity, quantity)
    ax.set_title(f"rendered {name}" + (" (column along z)" if column else ""))
    ax.figure.colorbar(shown, ax=ax, label=(f"column {name} (per unit area)" if column else name))
    return image, extent


def render_figure(snapshot, quantity="density", pixels=PIXELS):
    """The rendered field; beside it, for a toy star's density, rendered minus exact."""
    star = exact_star(snapshot.parameters) if quantity in ("density", "rho", "Density") else None
    fig, axes = subplots(1, 2 if star else 1, figsize=(11.5, 4.8) if star else (6.2, 5),
                             constrained_layout=True, squeeze=False)
    image, extent = render_panel(axes[0, 0], snapshot, quantity, pixels)
    if star:
        _difference_panel(axes[0, 1], snapshot, image, extent, star)
    fig.suptitle(f"t = {snapshot.time:.4g}   N = {snapshot.n}   {snapshot.dim}D   "
                 f"kernel: {snapshot.parameters.get('kernel.kind', '?')}   {image.shape[1]}^2 pixels")
    return fig


def _difference_panel(ax, snapshot, image, extent, star):
    """(rendered - exact) / exact peak, with the star's R and 0.8 R, and the pixel L1 error."""
    X, Y = pixel_centres(extent, image.shape)
    exact = exact_image(star, snapshot.dim, X, Y)
    peak = float(exact.max())
    diff = (image - exact) / peak
    radius = star[-1]
    inside = np.hypot(X, Y) < 0.8 * radius
    # Scaled to the interior, where the star should match; the surface (|diff| ~5%, SPH's
    # smoothed edge) saturates rather than washing the interior out.
    limit = 2.0 * float(np.percentile(np.abs(diff[inside]), 99)) if inside.any() else 0.0
    limit = limit or float(np.abs(diff).max()) or 1e-3
    shown = ax.imshow(diff, origin="lower", extent=extent, cmap="RdBu_r", vmin=-limit, vmax=limit,
                      interpolation="nearest")
    from matplotlib.patches import Circle

    for r, style in ((radius, "-"), (0.8 * radius, ":")):
        ax.add_patch(Circle((0, 0), r, fill=False, ec="0.3", ls=style, lw=0.8))
    l1 = np.abs(image - exact)[inside].sum() / exact[inside].sum()
    ax.text(0.02, 0.97, f"pixel L1 error (r < 0.8 R): {l1:.2%}", transform=ax.transAxes, va="top",
            bbox=dict(fc="white", ec="0.7"))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    what = "column density" if snapshot.dim == 3 else "density"
    ax.set_title(f"rendered - exact toy star {what}")
    ax.figure.colorbar(shown, ax=ax, extend="both", label=f"difference / exact central {what}")


def diagnostics_figure(folder):
    """Energies and the total's relative drift, momentum and angular momentum, dt, over time."""
    d = read_diagnostics(folder)
    if d["time"].size == 0:
        raise ValueError(f"{folder}/diagnostics.csv: no diagnostics rows")
    t = d["time"]
    fig, axes = subplots(2, 2, figsize=(11, 7.5), constrained_layout=True, sharex=True)
    energy, drift, momentum, step = axes.flat
    for key, label in (("kinetic_energy", "kinetic"), ("internal_energy", "internal"),
                       ("potential_energy", "potential"), ("total_energy", "total")):
        energy.plot(t, d[key], label=label, lw=2 if key == "total_energy" else 1.2)
    energy.set_ylabel("energy")
    energy.legend(loc="best")
    energy.set_title("energies")
    e0 = d["total_energy"][0]
    drift.plot(t, (d["total_energy"] - e0) / (abs(e0) or 1.0), "k-", lw=1.2)
    drift.set_ylabel("(E - E(0)) / |E(0)|")
    drift.set_title("relative drift of the total energy")
    for key, label in (("momentum_x", "p_x"), ("momentum_y", "p_y"), ("momentum_z", "p_z"),
                       ("angular_momentum_z", "L_z")):
        momentum.plot(t, d[key], label=label, lw=1.2, ls="--" if key.startswith("angular") else "-")
    momentum.set_ylabel("total momentum, angular momentum")
    momentum.set_title("momentum and angular momentum (about the origin)")
    momentum.legend(loc="best")
    steps, dts = t[1:], d["dt"][1:]     # row 0 is the initial state (dt = 0)
    step.plot(steps, dts, "-", lw=1.2)
    if dts.size and dts.min() > 0 and dts.max() > 3 * dts.min():
        step.set_yscale("log")
    elif dts.size:   # a fixed dt: no 1e-14 offset axis, just the value
        step.ticklabel_format(axis="y", useOffset=False)
        step.set_ylim(0.0, 1.25 * float(dts.max()) or 1.0)
    step.set_ylabel("dt")
    step.set_title(f"time step ({int(d['step'][-1])} steps)")
    for ax in (momentum, step):
        ax.set_xlabel("time")
    fig.suptitle(f"{Path(folder).name}: diagnostics over time")
    return fig
