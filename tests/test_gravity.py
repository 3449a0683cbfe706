"""Self-gravity (sphsim.engine.gravity) against closed forms and O(N^2) NumPy references: the
cubic spline's softened field (Price & Monaghan 2007's closed form), the direct sum pair by pair,
the tree against the direct sum as the opening angle closes, momentum, the uniform sphere's
potential energy, the variable-h softening correction, threads and input order."""
import numba
import numpy as np
import pytest

from sphsim.engine import kernels
from sphsim.engine.gravity import Field
from sphsim.engine.gravity.softening import softening_tables

import naive


def cubic_softened(r, h):
    """Price & Monaghan (2007) appendix, M4 cubic spline with support 2h: (force per unit G m
    along -r_hat, as |a|, and potential per unit G m)."""
    q = r / h
    inner, outer = q < 1, (q >= 1) & (q < 2)
    force = 1.0 / np.maximum(r, 1e-300) ** 2
    pot = -1.0 / np.maximum(r, 1e-300)
    force = np.where(inner, (4 / 3 * q - 6 / 5 * q**3 + 0.5 * q**4) / h**2, force)
    force = np.where(outer, (8 / 3 * q - 3 * q**2 + 6 / 5 * q**3 - q**4 / 6 - 1 / (15 * q**2)) / h**2, force)
    pot = np.where(inner, (2 / 3 * q**2 - 0.3 * q**4 + 0.1 * q**5 - 7 / 5) / h, pot)
    pot = np.where(outer, (4 / 3 * q**2 - q**3 + 0.3 * q**4 - q**5 / 30 - 8 / 5 + 1 / (15 * np.maximum(q, 1e-300))) / h, pot)
    return force, pot


def ball(n, seed=1, radius=1.0):
    rng = np.random.default_rng(seed)
    d = rng.standard_normal((3, n))
    d /= np.linalg.norm(d, axis=0)
    return radius * rng.random(n) ** (1 / 3) * d, rng


def reference_field(x, m, h, G=1.0):
    """The symmetric softened sum, pair by pair, with the closed-form cubic spline."""
    dx, r = naive.pair_geometry(x, 3)
    np.fill_diagonal(r, 1.0)
    fi, pi = cubic_softened(r, h[:, None])
    fj, pj = cubic_softened(r, h[None, :])
    force = 0.5 * (fi + fj)
    np.fill_diagonal(force, 0.0)
    pot = 0.5 * (pi + pj)
    np.fill_diagonal(pot, 0.0)
    acc = -G * (m[None, :] * force / r * dx).sum(axis=2)
    return acc, G * pot @ m


def test_softened_field_of_a_point_mass_is_the_closed_form():
    soft = softening_tables("cubic_spline")
    h = 0.3
    r = np.linspace(1e-4, 2.5 * 2 * h, 997)
    x = np.zeros((3, 2))
    field = Field("cubic_spline", 1.0, 0.5, "direct")
    got_force, got_pot = [], []
    for ri in r:
        x[0, 1] = ri
        out = field(x, np.array([0.0, 1.0]), np.array([h, h]), np.array([1, 2]))
        got_force.append(out.acc[0, 0])   # pulled towards +x
        got_pot.append(out.phi[0])
    force, pot = cubic_softened(r, h)
    np.testing.assert_allclose(got_force, force, rtol=1e-6)
    np.testing.assert_allclose(got_pot, pot, rtol=1e-6)
    assert soft.force[0] == pytest.approx(4 / 3, rel=1e-9)


@pytest.mark.parametrize("name", list(kernels.KERNELS))
def test_every_kernels_softening_is_newtonian_at_its_support_and_consistent(name):
    soft = softening_tables(name)
    S = soft.support
    assert soft.force[-1] == pytest.approx(1 / S**3, rel=1e-9)   # all the mass inside
    assert soft.potential[-1] == pytest.approx(1 / S, rel=1e-12)
    q = np.arange(soft.force.size) * soft.step
    # -dP/dq = M(q)/q^2 = q F(q): the potential is the force's integral
    dpdq = np.gradient(soft.potential, soft.step)
    inner = slice(8, -8)
    np.testing.assert_allclose(-dpdq[inner], (q * soft.force)[inner], atol=2e-6 * soft.force[0] * S)
    assert np.all(np.diff(soft.potential) <= 1e-15)   # deepest at the centre


def test_direct_sum_equals_the_pair_sum_and_conserves_momentum():
    x, rng = ball(300)
    m = rng.uniform(0.5, 1.5, 300) / 300
    h = rng.uniform(0.05, 0.3, 300)
    out = Field("cubic_spline", 2.0, 0.5, "direct")(x, m, h, np.arange(1, 301))
    acc, phi = reference_field(x, m, h, G=2.0)
    np.testing.assert_allclose(out.acc, acc, rtol=1e-6, atol=1e-6 * np.abs(acc).max())
    np.testing.assert_allclose(out.phi, phi, rtol=1e-6)
    momentum = (m * out.acc).sum(axis=1)
    assert np.abs(momentum).max() < 1e-14 * (m * np.abs(out.acc)).sum()


def test_tree_approaches_the_direct_sum_as_the_opening_angle_closes():
    n = 4000
    x, _ = ball(n, seed=2)
    m, h, ids = np.full(n, 1 / n), np.full(n, 0.08), np.arange(1, n + 1)
    exact = Field("cubic_spline", 1.0, 0.5, "direct")(x, m, h, ids)
    medians = []
    for theta in (1.0, 0.7, 0.5, 0.3):
        out = Field("cubic_spline", 1.0, theta)(x, m, h, ids)
        err = np.linalg.norm(out.acc - exact.acc, axis=0) / np.linalg.norm(exact.acc, axis=0)
        medians.append(np.median(err))
        np.testing.assert_allclose(out.dphi, exact.dphi, rtol=1e-12, atol=1e-14)   # near pairs: always direct
    assert all(a > 1.5 * b for a, b in zip(medians, medians[1:])), medians
    assert medians[3] < 5e-4   # a random sphere; the polytrope's figures: benchmarks/gravity.py


def test_uniform_sphere_potential_energy_is_minus_three_fifths():
    n = 6000
    x, _ = ball(n, seed=3)
    m = np.full(n, 1 / n)
    out = Field("cubic_spline", 1.0, 0.5)(x, m, np.full(n, 0.02), np.arange(1, n + 1))
    # a random sphere's pair sum lies within its discreteness (~1/sqrt(N) of the binding) of -3/5
    assert 0.5 * m @ out.phi == pytest.approx(-0.6, rel=0.01)


def correction_reference(x, m, h, rho, omega, G=1.0):
    """-(1/2) sum_j m_j (z_i grad_i W_ij(h_i) + z_j grad_i W_ij(h_j)), z = zeta / Omega,
    zeta_i = -(h_i / (3 rho_i)) G sum_j m_j dphi_ij/dh_i, the h-derivative by finite differences
    of the closed-form potential."""
    dx, r = naive.pair_geometry(x, 3)
    np.fill_diagonal(r, 1.0)
    eps = 1e-6
    dphidh = (cubic_softened(r, h[:, None] * (1 + eps))[1] - cubic_softened(r, h[:, None] * (1 - eps))[1]) / (2 * eps * h[:, None])
    np.fill_diagonal(dphidh, 0.0)
    z = -(h / (3 * rho)) * G * (dphidh @ m) / omega
    _, Fi = naive.kernel_values("cubic_spline", 3, r, h[:, None])
    _, Fj = naive.kernel_values("cubic_spline", 3, r, h[None, :])
    coef = z[:, None] * Fi + z[None, :] * Fj
    np.fill_diagonal(coef, 0.0)
    return -0.5 * (m[None, :] * coef * dx).sum(axis=2)


@pytest.mark.parametrize("method", ["direct", "tree"])
def test_variable_h_softening_correction_equals_the_pair_sum(method):
    """Under variable h the force loop adds the correction (physics.self_gravity_softening):
    the accelerations with self_gravity minus those without are the field plus the O(N^2)
    correction, at the h, rho and Omega the evaluation solved."""
    from sphsim.engine.forces import Forces
    from sphsim.scene.registry import derive, scene_module

    import sphsim

    sets = {"particles.n": 400, "kernel.kind": "cubic_spline", "gravity.method": method}
    with_it = sphsim.load_scene("polytrope", {**sets, "effects": ["pressure", "self_gravity", "variable_h"]})
    without = sphsim.load_scene("polytrope", {**sets, "effects": ["pressure", "variable_h"]})
    derived = derive(with_it)
    S0, _ = scene_module("polytrope").initial_state(with_it, derived, relax=None)
    S0.x[:] += np.random.default_rng(4).normal(0.0, 0.01, S0.x.shape)   # not a lattice: every term counts
    a = Forces(with_it, derived)(S0.__class__(*[v.copy() for v in S0]))
    b = Forces(without, derived)(S0.__class__(*[v.copy() for v in S0]))
    a_acc, b_acc = a.a[:, a.ids.argsort()], b.a[:, b.ids.argsort()]
    S = a.__class__(*[v[..., a.ids.argsort()] for v in a])
    field = Field("cubic_spline", 1.0, 0.5, method)(S.x, S.m, S.h, S.ids).acc
    expected = field + correction_reference(S.x, S.m, S.h, S.rho, S.omega)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(a_acc - b_acc, expected, rtol=1e-6, atol=1e-9 * scale)
    assert np.abs(correction_reference(S.x, S.m, S.h, S.rho, S.omega)).max() > 0.01 * scale   # it matters


def test_field_is_the_same_bits_for_any_thread_count_and_input_order():
    n = 3000
    x, rng = ball(n, seed=5)
    m, h, ids = rng.uniform(0.5, 1.5, n) / n, rng.uniform(0.03, 0.1, n), np.arange(1, n + 1)
    perm = rng.permutation(n)
    before = numba.get_num_threads()
    try:
        for method in ("tree", "direct"):
            field = Field("cubic_spline", 1.0, 0.6, method)
            results = []
            for threads in (1, 2):
                numba.set_num_threads(threads)
                results.append(field(x, m, h, ids))
            shuffled = field(x[:, perm], m[perm], h[perm], ids[perm])
            for a, b in zip(results[0], results[1]):
                assert a.tobytes() == b.tobytes(), method
            for a, b in zip(results[1], shuffled):
                assert a[..., perm].tobytes() == b.tobytes(), method
    finally:
        numba.set_num_threads(before)
