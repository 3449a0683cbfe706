"""Analysis of a snapshot against its exact solution: numbers only, no figures.

A `snapshot` here is a sphsim.io.snapshot.Snapshot (or anything with .time, .parameters and .data by
Particles attribute).
"""
import math

import numpy as np

from sphsim.analysis.exact import adiabatic_index, mode_velocity, profile_l1_error, sod_solution

SHOCK_TUBE_WINDOW = 0.5   # compared with the exact solution on |x| < 0.5, away from the free ends


def centre_of_mass(m, x):
    """sum m x / sum m of masses m (N,) at positions (or velocities) x (3, N)."""
    return (m * x).sum(axis=1) / m.sum()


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


def shock_tube_errors(snapshot):
    """Relative L1 errors ``sum|q - q_exact| / sum|q_exact|`` of density, velocity, pressure and
    internal energy on ``|x| < 0.5`` against the exact Riemann solution."""
    x, d = snapshot.data["x"][0], snapshot.data
    inside = np.abs(x) < SHOCK_TUBE_WINDOW
    exact = sod_solution(x[inside], snapshot.time, **sod_state(snapshot.parameters))
    sph = (d["rho"][inside], d["v"][0][inside], d["P"][inside], d["u"][inside])
    return {name: float(np.abs(a - b).sum() / np.abs(b).sum())
            for name, a, b in zip(("density", "velocity", "pressure", "internal energy"), sph, exact)}


def sod_state(p):
    """The two states of a shock tube run from its stored parameters, as sod_solution takes them."""
    return dict(rho_l=p["shock_tube.rho_left"], p_l=p["shock_tube.p_left"], rho_r=p["shock_tube.rho_right"],
                p_r=p["shock_tube.p_right"], gamma=adiabatic_index(p["eos.gamma"], p["eos.n"]))


def summary_line(snapshot):
    """One line comparing a snapshot with its exact solution, or None."""
    if snapshot.parameters.get("scene") == "shock_tube":
        if snapshot.time <= 0:
            return None
        errors = shock_tube_errors(snapshot)
        return "shock tube vs exact Riemann solution, relative L1 (|x| < 0.5): " + \
            ", ".join(f"{k} {v:.2%}" for k, v in errors.items())
    if snapshot.parameters.get("scene") == "polytrope":
        from sphsim.analysis.self_gravity import polytrope_error

        return f"density profile vs Lane-Emden n = 1: relative L1 error {polytrope_error(snapshot):.3%} (r < 0.8 R)"
    error = profile_error(snapshot)
    if error is None or not np.isfinite(error):
        return None
    return f"density profile vs exact toy star: relative L1 error {error:.3%} (r < 0.8 R)"


def crossing_period(t, a, cubic=True):
    """Period of an oscillation from the mean spacing of its zero crossings (two per period).

    cubic: each crossing is the root of a cubic through the four samples around it (for
    coarse samples such as snapshots: at output.every = 0.2 on the 1D m = 2 mode linear
    interpolation is off by 2.5e-4, the cubic by < 1e-5 against every step); else the linear
    interpolation between the two samples around it (enough for samples taken every step)."""
    crossings = []
    for i in np.flatnonzero(np.sign(a[:-1]) * np.sign(a[1:]) < 0):
        linear = t[i] - a[i] * (t[i + 1] - t[i]) / (a[i + 1] - a[i])
        roots = []
        if cubic:
            lo, hi = max(i - 1, 0), min(i + 3, t.size)
            fit = np.polynomial.Polynomial.fit(t[lo:hi], a[lo:hi], hi - lo - 1)
            roots = [r.real for r in fit.roots() if abs(r.imag) < 1e-12 and t[i] <= r.real <= t[i + 1]]
        crossings.append(roots[0] if roots else linear)
    return 2.0 * float(np.mean(np.diff(crossings))) if len(crossings) >= 3 else math.nan


def mode_measure(m, radius):
    phi = lambda S: mode_velocity(S.x[0], m, radius)
    return lambda S: float(np.sum(S.m * S.v[0] * phi(S)) / np.sum(S.m * phi(S) ** 2))


def homologous_slope(S):
    """``A = sum m x.v / sum m |x|^2``: the v = A x of a homologous (breathing) oscillation."""
    return float(np.sum(S.m * (S.x * S.v).sum(axis=0)) / np.sum(S.m * (S.x**2).sum(axis=0)))
