"""Exact toy-star solutions (Monaghan & Price 2004; ../shared/reference/physics.md section 1)."""
import math

import numpy as np

from sphsim.errors import ConfigError


def _mass_factor(n, d):
    return math.gamma(n + 1 + d / 2) / math.gamma(n + 1)


def checked_lambda(mass, radius, k, n, d, keys):
    """toy_star_lambda, or a ConfigError naming `keys` when it overflows (n -> 0)."""
    try:
        lam = toy_star_lambda(mass, radius, k, n, d)
    except (OverflowError, ZeroDivisionError):
        lam = math.inf
    if not (math.isfinite(lam) and lam > 0):
        raise ConfigError(f"{keys}: the lambda that holds this star is not a finite number "
                          f"(M = {mass:g}, R = {radius:g}, k = {k:g}, n = {n:g}); give toy_gravity.lambda")
    return lam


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


# -- oscillations (Monaghan & Price 2004; physics.md section 1) ---------------------------------

def adiabatic_index(gamma, n):
    """gamma of a scene's eos.gamma: the number given, or for 'auto' the polytrope's 1 + 1/n."""
    return 1.0 + 1.0 / n if gamma == "auto" else gamma


def mode_frequency(lam, gamma, m):
    """omega of 1D linear mode m: omega_m^2 = lambda [1 + m + (gamma - 1) m (m + 1)/2].

    m = 0 is the centre-of-mass sloshing, m = 1 the breathing mode; for gamma = 2,
    omega_m^2 = lambda (m + 1)(m + 2)/2. (In d dimensions: omega^2/lambda = l + 2j +
    (gamma - 1) j (2j + 2l + d - 2); in 1D, l = (m + 1) mod 2 and j = (m + 1) // 2.)
    """
    return math.sqrt(lam * (1.0 + m + (gamma - 1.0) * m * (m + 1) / 2.0))


def breathing_frequency(lam, gamma, dim):
    """omega of the breathing mode v ~ r: omega^2 = lambda (2 + (gamma - 1) d)."""
    return math.sqrt(lam * (2.0 + (gamma - 1.0) * dim))


def legendre_derivative(order, s):
    """P'_order(s) by the recurrence (P'_{k+1} = P'_{k-1} + (2k + 1) P_k)."""
    s = np.asarray(s, dtype=float)
    p_prev, p = np.ones_like(s), s.copy()          # P_0, P_1
    dp_prev, dp = np.zeros_like(s), np.ones_like(s)  # P'_0, P'_1
    if order == 0:
        return dp_prev
    for k in range(1, order):
        p_prev, p, dp_prev, dp = p, ((2 * k + 1) * s * p - k * p_prev) / (k + 1), dp, dp_prev + (2 * k + 1) * p
    return dp


def mode_velocity(x, m, radius):
    """Velocity eigenfunction of 1D mode m for gamma = 2: P'_{m+1}(x/R)."""
    return legendre_derivative(m + 1, np.asarray(x) / radius)


# -- the homologous nonlinear solution ----------------------------------------------------------

def homologous_rhs(t, y, lam, k, gamma, dim, nu=0.0):
    """d(H, C, A)/dt for v = A x, ``rho^(gamma-1) = H - C |x|^2``."""
    H, C, A = y
    F = 2.0 * k * gamma / (gamma - 1.0)
    return [-(gamma - 1.0) * dim * A * H, -(2.0 + (gamma - 1.0) * dim) * A * C, F * C - lam - A * A - nu * A]


def static_hc(lam, k, n, radius):
    """(H, C) of the static star: rho^(1/n) = H - C r^2."""
    c = lam / (2.0 * k * (1.0 + n))
    return c * radius**2, c


def homologous_solution(times, lam, k, n, dim, radius, a0, nu=0.0):
    """(H, C, A) at `times` for the static star of `radius` given v = a0 x at t = 0."""
    from scipy.integrate import solve_ivp

    H0, C0 = static_hc(lam, k, n, radius)
    gamma = 1.0 + 1.0 / n
    sol = solve_ivp(homologous_rhs, (0.0, float(np.max(times))), [H0, C0, a0], t_eval=times,
                    args=(lam, k, gamma, dim, nu), rtol=1e-11, atol=1e-13, method="DOP853")
    return sol.y


def homologous_invariants(H, C, A, lam, k, gamma, dim):
    """The two nu = 0 invariants: H^(n + d/2) C^(-d/2) and (A^2 + lambda + 2FC/((gamma-1)d)) C^(-2/(2+(gamma-1)d))."""
    n = 1.0 / (gamma - 1.0)
    F = 2.0 * k * gamma / (gamma - 1.0)
    mass = H ** (n + dim / 2.0) * C ** (-dim / 2.0)
    energy = (A * A + lam + 2.0 * F * C / ((gamma - 1.0) * dim)) * C ** (-2.0 / (2.0 + (gamma - 1.0) * dim))
    return mass, energy


# -- Sod shock tube: exact Riemann solver (Toro 2009, ch. 4) ------------------------------------

SOD = dict(rho_l=1.0, p_l=1.0, u_l=0.0, rho_r=0.125, p_r=0.1, u_r=0.0, gamma=1.4)


def _pressure_function(p, rho, pk, gamma):
    """Toro's f_K(p) and its derivative for one side."""
    a = math.sqrt(gamma * pk / rho)
    if p > pk:   # shock
        A, B = 2.0 / ((gamma + 1.0) * rho), (gamma - 1.0) / (gamma + 1.0) * pk
        root = math.sqrt(A / (p + B))
        return (p - pk) * root, root * (1.0 - 0.5 * (p - pk) / (B + p))
    ratio = p / pk   # rarefaction
    return (2.0 * a / (gamma - 1.0) * (ratio ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0),
            ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (rho * a))


def riemann_star(rho_l, p_l, u_l, rho_r, p_r, u_r, gamma):
    """(p*, u*) of the Riemann problem by Newton iteration on f_L + f_R + du = 0."""
    p = 0.5 * (p_l + p_r)
    for _ in range(100):
        fl, dl = _pressure_function(p, rho_l, p_l, gamma)
        fr, dr = _pressure_function(p, rho_r, p_r, gamma)
        step = (fl + fr + u_r - u_l) / (dl + dr)
        p = max(p - step, 1e-14)
        if abs(step) < 1e-14 * p:
            break
    fl, _ = _pressure_function(p, rho_l, p_l, gamma)
    fr, _ = _pressure_function(p, rho_r, p_r, gamma)
    return p, 0.5 * (u_l + u_r) + 0.5 * (fr - fl)


def sod_solution(x, t, x0=0.0, **state):
    """(rho, u, p, e) of the exact Riemann problem at positions x and time t (Sod's state default)."""
    s = {**SOD, **state}
    g, rl, pl, ul, rr, pr, ur = s["gamma"], s["rho_l"], s["p_l"], s["u_l"], s["rho_r"], s["p_r"], s["u_r"]
    ps, us = riemann_star(rl, pl, ul, rr, pr, ur, g)
    al, ar = math.sqrt(g * pl / rl), math.sqrt(g * pr / rr)
    out = np.empty((4, np.size(x)))
    for i, xi in enumerate(np.atleast_1d(x)):
        out[:, i] = _sample((xi - x0) / t, ps, us, rl, pl, ul, al, rr, pr, ur, ar, g)
    rho, u, p = out[0], out[1], out[2]
    return rho, u, p, p / ((g - 1.0) * rho)


def _sample(s, ps, us, rl, pl, ul, al, rr, pr, ur, ar, g):
    gm, gp = (g - 1.0) / (g + 1.0), 2.0 / (g + 1.0)
    if s <= us:   # left of the contact
        if ps > pl:
            shock = ul - al * math.sqrt((g + 1) / (2 * g) * ps / pl + (g - 1) / (2 * g))
            rho = rl * (ps / pl + gm) / (gm * ps / pl + 1.0)
            return (rl, ul, pl, 0) if s < shock else (rho, us, ps, 0)
        head, a_star = ul - al, al * (ps / pl) ** ((g - 1) / (2 * g))
        tail = us - a_star
        if s < head:
            return rl, ul, pl, 0
        if s > tail:
            return rl * (ps / pl) ** (1 / g), us, ps, 0
        u = gp * (al + (g - 1) / 2 * ul + s)
        rho = rl * (gp + gm / al * (ul - s)) ** (2 / (g - 1))
        return rho, u, pl * (rho / rl) ** g, 0
    if ps > pr:   # right of the contact
        shock = ur + ar * math.sqrt((g + 1) / (2 * g) * ps / pr + (g - 1) / (2 * g))
        rho = rr * (ps / pr + gm) / (gm * ps / pr + 1.0)
        return (rr, ur, pr, 0) if s > shock else (rho, us, ps, 0)
    head, a_star = ur + ar, ar * (ps / pr) ** ((g - 1) / (2 * g))
    tail = us + a_star
    if s > head:
        return rr, ur, pr, 0
    if s < tail:
        return rr * (ps / pr) ** (1 / g), us, ps, 0
    u = gp * (-ar + (g - 1) / 2 * ur + s)
    rho = rr * (gp - gm / ar * (ur - s)) ** (2 / (g - 1))
    return rho, u, pr * (rho / rr) ** g, 0
