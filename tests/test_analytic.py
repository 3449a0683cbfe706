"""The exact solutions on their own: invariants, limits, and the published numbers."""
import math

import numpy as np
import pytest
from scipy.special import betainc

from sphsim.analysis import exact as analytic


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("n", [0.5, 1.0, 1.5, 3.0])
def test_static_star_holds_its_mass(dim, n):
    lam = analytic.toy_star_lambda(2.0, 0.75, 0.1, n, dim)
    r = np.linspace(0, 0.75, 200001)
    shell = {1: 2.0, 2: 2 * math.pi * r, 3: 4 * math.pi * r**2}[dim]
    mass = np.trapezoid(shell * analytic.toy_star_density(r, lam, 0.1, n, 0.75), r)
    assert mass == pytest.approx(2.0, rel=1e-6)
    # enclosed mass fraction against the regularised incomplete beta function (physics.md)
    half = r <= 0.5
    inner = np.trapezoid((shell * analytic.toy_star_density(r, lam, 0.1, n, 0.75))[half], r[half])
    assert inner / 2.0 == pytest.approx(betainc(dim / 2, n + 1, (0.5 / 0.75) ** 2), rel=1e-5)


@pytest.mark.parametrize("dim, gamma", [(1, 2.0), (1, 5 / 3), (2, 2.0), (3, 5 / 3), (3, 1.4)])
def test_homologous_invariants_hold(dim, gamma):
    n = 1 / (gamma - 1)
    lam = analytic.toy_star_lambda(2.0, 0.75, 0.1, n, dim)
    t = np.linspace(0, 15, 301)
    H, C, A = analytic.homologous_solution(t, lam, 0.1, n, dim, 0.75, a0=0.6)
    mass, energy = analytic.homologous_invariants(H, C, A, lam, 0.1, gamma, dim)
    assert np.ptp(mass) / mass[0] < 1e-9 and np.ptp(energy) / energy[0] < 1e-9
    assert np.ptp(A) > 0.5   # it really oscillates


@pytest.mark.parametrize("dim, gamma", [(1, 2.0), (2, 2.0), (3, 5 / 3), (3, 1.4), (1, 1.5)])
def test_small_amplitude_nonlinear_period_is_the_linear_breathing_period(dim, gamma):
    n = 1 / (gamma - 1)
    lam = analytic.toy_star_lambda(2.0, 0.75, 0.1, n, dim)
    omega = analytic.breathing_frequency(lam, gamma, dim)
    t = np.linspace(0, 6 * 2 * math.pi / omega, 60001)
    _, _, A = analytic.homologous_solution(t, lam, 0.1, n, dim, 0.75, a0=1e-4)
    crossings = t[1:][np.sign(A[1:]) != np.sign(A[:-1])]
    assert 2 * np.mean(np.diff(crossings)) == pytest.approx(2 * math.pi / omega, rel=1e-4)


def test_1d_breathing_is_mode_one_and_linear_frequencies_match_gamma_2_form():
    lam = 1.7
    assert analytic.mode_frequency(lam, 2.0, 1) == pytest.approx(analytic.breathing_frequency(lam, 2.0, 1))
    for m in range(6):
        assert analytic.mode_frequency(lam, 2.0, m) ** 2 == pytest.approx(lam * (m + 1) * (m + 2) / 2)


@pytest.mark.parametrize("a0", [0.01, 0.5, 1.5])
def test_2d_n1_breathing_period_is_pi_over_sqrt_lambda_at_any_amplitude(a0):
    lam = analytic.toy_star_lambda(2.0, 0.75, 0.1, 1.0, 2)
    t = np.linspace(0, 5 * math.pi / math.sqrt(lam), 50001)
    _, _, A = analytic.homologous_solution(t, lam, 0.1, 1.0, 2, 0.75, a0)
    crossings = t[1:][np.sign(A[1:]) != np.sign(A[:-1])]
    assert 2 * np.mean(np.diff(crossings)) == pytest.approx(math.pi / math.sqrt(lam), rel=1e-4)


def test_sod_star_state_and_wave_pattern():
    p, u = analytic.riemann_star(1.0, 1.0, 0.0, 0.125, 0.1, 0.0, 1.4)
    assert p == pytest.approx(0.30313, abs=5e-6) and u == pytest.approx(0.92745, abs=5e-6)
    x = np.array([-0.4, -0.1, 0.1, 0.25, 0.4])
    rho, vel, pres, e = analytic.sod_solution(x, 0.2)
    assert (rho[0], pres[0], vel[0]) == (1.0, 1.0, 0.0)          # undisturbed left
    assert (rho[-1], pres[-1], vel[-1]) == (0.125, 0.1, 0.0)     # ahead of the shock
    assert pres[2] == pytest.approx(0.30313, abs=1e-5) and vel[3] == pytest.approx(0.92745, abs=1e-5)
    assert rho[2] == pytest.approx(0.42632, abs=1e-4) and rho[3] == pytest.approx(0.26557, abs=1e-4)
    np.testing.assert_allclose(e, pres / (0.4 * rho))


def test_legendre_derivatives():
    s = np.linspace(-1, 1, 7)
    np.testing.assert_allclose(analytic.legendre_derivative(2, s), 3 * s)
    np.testing.assert_allclose(analytic.legendre_derivative(3, s), (15 * s**2 - 3) / 2)
    np.testing.assert_allclose(analytic.legendre_derivative(4, s), (140 * s**3 - 60 * s) / 8)
