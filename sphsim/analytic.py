"""Exact toy-star solutions (Monaghan & Price 2004; ../shared/reference/physics.md section 1)."""
import math

import numpy as np


def _mass_factor(n, d):
    return math.gamma(n + 1 + d / 2) / math.gamma(n + 1)


def toy_star_lambda(mass, radius, k, n, d):
    """lambda that holds a polytrope (P = k rho^(1+1/n)) of `mass` at `radius` in d dimensions.

    lambda = 2k(1+n) pi^(-d/(2n)) [M Gamma(n+1+d/2) / (R^d Gamma(n+1))]^(1/n) / R^2;
    for n = 1: 3kM/R^3 (1D), 8kM/(pi R^4) (2D), 15kM/(2 pi R^5) (3D).
    """
    core = (mass * _mass_factor(n, d) / radius**d) ** (1.0 / n)
    return 2.0 * k * (1.0 + n) * math.pi ** (-d / (2.0 * n)) * core / radius**2


def toy_star_radius(mass, lam, k, n, d):
    """Equilibrium radius of the star of `mass` under `lam` (toy_star_lambda solved for R)."""
    rhs = 2.0 * k * (1.0 + n) * math.pi ** (-d / (2.0 * n)) * (mass * _mass_factor(n, d)) ** (1.0 / n)
    return (rhs / lam) ** (1.0 / (2.0 + d / n))


def toy_star_density(r, lam, k, n, radius):
    """rho(r) = [lambda (R^2 - r^2) / (2k(1+n))]^n inside R, 0 outside (any dimension)."""
    r = np.asarray(r, dtype=float)
    base = np.clip(lam * (radius**2 - r**2) / (2.0 * k * (1.0 + n)), 0.0, None)
    return base**n


def profile_l1_error(r, rho, lam, k, n, radius, r_max_fraction=0.8):
    """Relative L1 error sum|rho_i - rho(r_i)| / sum rho(r_i) over particles with r_i < 0.8 R."""
    inside = np.asarray(r) < r_max_fraction * radius
    exact = toy_star_density(np.asarray(r)[inside], lam, k, n, radius)
    if not inside.any() or exact.sum() == 0.0:
        return float("nan")
    return float(np.abs(np.asarray(rho)[inside] - exact).sum() / exact.sum())
