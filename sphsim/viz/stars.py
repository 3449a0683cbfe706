"""The end-of-run figure of the self-gravitating stars (polytrope, evrard): the rendered density
beside the radial density profile, against Lane-Emden (polytrope) or the start's 1/r (Evrard,
whose later states have no closed form; its test is the energies, sphsim.verify.self_gravity)."""
import numpy as np

from sphsim.analysis import self_gravity as exact
from sphsim.viz._figure import subplots

SCENES = ("polytrope", "evrard")


def is_star_under_self_gravity(parameters):
    """The polytrope, the Evrard cloud, or a collision of stars under self_gravity."""
    effects = parameters.get("effects")
    return parameters.get("scene") in SCENES or (
        parameters.get("scene") == "collision" and isinstance(effects, list) and "self_gravity" in effects)


def profile(snapshot):
    """(r from the centre of mass, rho, r grid, reference rho, its label)."""
    p, d = snapshot.parameters, snapshot.data
    m = d["m"]
    r = exact.radii(m, d["x"])
    mass, radius = float(p.get("exact.mass", m.sum())), float(p["exact.radius"])
    grid = np.linspace(1e-3 * radius, 1.05 * radius, 400)
    if p["scene"] == "polytrope":
        return r, d["rho"], grid, exact.polytrope_density(grid, mass, radius), "Lane-Emden n = 1"
    if p["scene"] == "collision":   # the merged pair against the cold star of their whole mass
        return (r, d["rho"], grid, exact.polytrope_density(grid, float(m.sum()), radius),
                "cold n = 1 polytrope of the total mass")
    return r, d["rho"], grid, exact.evrard_density(grid, mass, radius), "start: M / (2 pi R^2 r)"


def figure(snapshot):
    from sphsim.viz.figures import render_panel   # numba's import: only where a figure renders

    fig, (left, right) = subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    render_panel(left, snapshot)
    r, rho, grid, reference, label = profile(snapshot)
    right.semilogy(r, rho, ".", ms=2, alpha=0.4, label="SPH particles")
    right.semilogy(grid, reference, "k-", lw=1.2, label=label)
    right.set_ylim(max(rho.min(), 1e-3 * rho.max()) * 0.5, rho.max() * 2)
    right.set_xlabel("r (from the centre of mass)")
    right.set_ylabel("density")
    right.set_title("radial density profile")
    right.legend(loc="best")
    fig.suptitle(f"{snapshot.parameters['scene']}   t = {snapshot.time:.4g}   N = {snapshot.n}   3D   "
                 f"kernel: {snapshot.parameters.get('kernel.kind', '?')}   G = {snapshot.parameters.get('gravity.G', '?')}")
    return fig
