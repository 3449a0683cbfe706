"""Exact values for stars held by their own gravity.

The n = 1 polytrope (P = K rho^2): the Lane-Emden equation has the closed solution
theta = sin(xi)/xi, so rho(r) = rho_c sin(pi r/R) / (pi r/R) with R = sqrt(pi K / (2 G)) and
rho_c = pi M / (4 R^3); the mass inside r is M (sin xi - xi cos xi) / pi, xi = pi r / R.

The Evrard (1988) cloud: rho = M / (2 pi R^2 r) inside R, so M(r) = M (r/R)^2 and the potential
energy is -(2/3) G M^2 / R. A uniform sphere's is -(3/5) G M^2 / R.
"""
import numpy as np


def polytrope_radius(k, G):
    """R = sqrt(pi K / (2 G)) of the n = 1 polytrope (independent of its mass)."""
    return float(np.sqrt(np.pi * k / (2.0 * G)))


def polytrope_central_density(mass, radius):
    """rho_c = pi M / (4 R^3)."""
    return np.pi * mass / (4.0 * radius**3)


def polytrope_density(r, mass, radius):
    """rho(r) = rho_c sin(xi)/xi, xi = pi r / R, zero outside R."""
    xi = np.pi * np.asarray(r, dtype=float) / radius
    shape = np.where(xi > 0, np.sin(xi) / np.where(xi > 0, xi, 1.0), 1.0)
    return np.where(xi < np.pi, polytrope_central_density(mass, radius) * shape, 0.0)


def polytrope_mass_fraction(r, radius):
    """M(r) / M = (sin xi - xi cos xi) / pi, xi = pi r / R (1 outside R)."""
    xi = np.pi * np.clip(np.asarray(r, dtype=float) / radius, 0.0, 1.0)
    return (np.sin(xi) - xi * np.cos(xi)) / np.pi


def polytrope_potential_energy(mass, radius, G):
    """W = -(3/(5 - n)) G M^2 / R for a polytrope of index n: -(3/4) G M^2 / R at n = 1."""
    return -0.75 * G * mass**2 / radius


def evrard_density(r, mass, radius):
    """rho = M / (2 pi R^2 r) inside R."""
    r = np.asarray(r, dtype=float)
    return np.where(r < radius, mass / (2.0 * np.pi * radius**2 * np.maximum(r, 1e-300)), 0.0)


def evrard_potential_energy(mass, radius, G):
    """-(2/3) G M^2 / R."""
    return -2.0 / 3.0 * G * mass**2 / radius


def uniform_sphere_potential_energy(mass, radius, G):
    """-(3/5) G M^2 / R."""
    return -0.6 * G * mass**2 / radius


def radius_of_mass_fraction(fraction, mass_fraction, radius, iterations=60):
    """r with mass_fraction(r, radius) = fraction (arrays), by bisection on [0, R]."""
    fraction = np.asarray(fraction, dtype=float)
    lo, hi = np.zeros_like(fraction), np.full_like(fraction, radius)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        below = mass_fraction(mid, radius) < fraction
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def density_l1(r, rho, exact, r_max):
    """Relative L1 of a density profile: sum abs(rho_i - exact(r_i)) / sum exact(r_i) over r_i < r_max."""
    inside = np.asarray(r) < r_max
    reference = exact(np.asarray(r)[inside])
    return float(np.abs(np.asarray(rho)[inside] - reference).sum() / reference.sum())


def polytrope_error(snapshot, within=0.8):
    """Relative L1 of a polytrope snapshot's density against Lane-Emden over r < within R, r from
    the centre of mass (the exact mass and radius from its stored exact.* parameters)."""
    d, p = snapshot.data, snapshot.parameters
    r = radii(d["m"], d["x"])
    mass, radius = float(p["exact.mass"]), float(p["exact.radius"])
    return density_l1(r, d["rho"], lambda s: polytrope_density(s, mass, radius), within * radius)


def radii(m, x):
    """Each particle's distance from the centre of mass of masses m (N,) at positions x (3, N): a
    star that drifted is measured about itself."""
    centre = (m * x).sum(axis=1) / m.sum()
    return np.sqrt(((x - centre[:, None]) ** 2).sum(axis=0))
