"""Verification cases for the lecture's sections 02-03: what its approximations and equations claim.

- `approximation`: the particle estimate and the gradient forms of sphsim.approximation against h
  on a lattice and against particle disorder, for two kernels.
- `collision_1977`: an off-axis collision with the 1977 and the 1982 equations of motion, and
  the drift of total momentum and angular momentum.
- `energy_forms`: the energy error of the u-form and the e-form over the Sod tube at two steps.
Each returns rows in sphsim.verify's format and saves its figures.
"""
import math
import time
from pathlib import Path

import numpy as np

from sphsim import approximation as ap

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
    """Interior mean |grad 1| h and |grad x - e_x| of every form against the disorder."""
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
    from sphsim.verify import _plt, row

    started = time.perf_counter()
    sides, n_dis = ((16, 32, 64), 32) if quick else ((16, 32, 64, 128), 64)
    lat = {k: lattice_errors(k, f, sides) for k, f in KERNELS}
    dis = {k: disorder_errors(k, f, n_dis) for k, f in KERNELS}
    wall = time.perf_counter() - started
    _lattice_figure(_plt(), lat, Path(out) / "approximation_h.png")
    _disorder_figure(_plt(), dis, n_dis, Path(out) / "approximation_disorder.png")
    rows = []
    for kernel, h_factor in KERNELS:
        e, h = lat[kernel]["estimate"], lat[kernel]["h"]
        order = math.log(e[-2] / e[-1]) / math.log(h[-2] / h[-1])
        case = f"lattice, {kernel}, h = {h_factor:g} dx"
        rows.append(row(case, "order of <A> error in h", order, 2.0, wall))
        rows.append(row(case, "grad x error (any form)", lat[kernel]["linear"][-1], 0.0, wall))
        at = DISORDERS.index(0.2)
        for form in ap.GRADIENT_FORMS:
            rows.append(row(f"20% disorder, {kernel}, N = {n_dis}^2", f"grad x error, {form}",
                            dis[kernel][form]["linear"][at], 0.0, wall))
    return rows


def _lattice_figure(plt, lat, path):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True, sharey=True)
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
    plt.close(fig)


def _disorder_figure(plt, dis, nside, path):
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), constrained_layout=True, sharex=True)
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
    axes[0, 0].legend(fontsize=7, loc="center right")
    fig.savefig(path, dpi=100)
    plt.close(fig)
