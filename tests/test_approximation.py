"""The lecture's particle approximation and operators (section 02) against O(N^2) references,
and what each gradient form gets right, on a lattice and on disordered particles."""
import numpy as np
import pytest

from sphsim.verify import approximation as ap
from sphsim.verify.lecture import lattice
import naive_lecture as nl

KERNELS = [("cubic_spline", 1.2), ("gaussian", 1.1)]   # (kernel, h / lattice spacing); 5.5 dx: no lattice pair on the cut


def setup(nside, kernel, h_factor, disorder=0.0, seed=1):
    x, dx = lattice(nside, disorder, seed)
    h = h_factor * dx
    nb = ap.neighbours(x, 2, h, kernel)
    m = np.full(x.shape[1], dx * dx)
    inner = np.all((x[:2] > 0.25) & (x[:2] < 0.75), axis=0)   # farther than the support from the edge
    return x, h, nb, m, ap.density(nb, m), inner


def close(a, b):
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())


@pytest.mark.parametrize("disorder", [0.0, 0.3])
@pytest.mark.parametrize("kernel, h_factor", KERNELS)
def test_operators_match_reference(kernel, h_factor, disorder):
    x, h, nb, m, rho, _ = setup(16, kernel, h_factor, disorder)
    rng = np.random.default_rng(2)
    m = m * rng.uniform(0.5, 1.5, m.size)
    rho = ap.density(nb, m)
    A, V = rng.normal(size=m.size), rng.normal(size=(3, m.size))
    close(rho, (nl.pairs(x, h, kernel, 2)[0] * m[None, :]).sum(axis=1))
    close(ap.estimate(nb, m, rho, A), nl.estimate(x, m, rho, A, h, kernel, 2))
    close(ap.gradient(nb, m, rho, A, "direct"), nl.gradient_direct(x, m, rho, A, h, kernel, 2))
    for form in (1, 2, 3):
        close(ap.gradient(nb, m, rho, A, f"symmetric_{form}"), nl.gradient_symmetric(x, m, rho, A, h, kernel, 2, form))
    close(ap.gradient(nb, m, rho, A, "conservative"), nl.gradient_conservative(x, m, rho, A, h, kernel, 2))
    close(ap.divergence(nb, m, rho, V), nl.divergence_direct(x, m, rho, V, h, kernel, 2))
    close(ap.curl(nb, m, rho, V), nl.curl_direct(x, m, rho, V, h, kernel, 2))


@pytest.mark.parametrize("kernel, h_factor", KERNELS)
def test_constant_fields(kernel, h_factor):
    """The (A_j - A_i) forms give 0 for a constant wherever the particles are; the others only where
    the stencil is symmetric (lattice interior). Measured at 20% disorder, mean |grad 1| h:
    direct 0.11 (cubic) / 0.079 (Gaussian), symmetric_3 0.098 / 0.062, conservative 0.23 / 0.16."""
    for disorder in (0.0, 0.2):
        x, h, nb, m, rho, inner = setup(48, kernel, h_factor, disorder)
        one = np.ones(m.size)
        for form in ap.GRADIENT_FORMS:
            g = np.sqrt((ap.gradient(nb, m, rho, one, form) ** 2).sum(axis=0)) * h
            if form in ("symmetric_1", "symmetric_2"):
                assert g.max() == 0.0, form              # every pair term is exactly 0
            elif disorder == 0.0:
                assert g[inner].max() < 1e-13, form       # cancels by symmetry alone...
                assert g[~inner].max() > 1e-2, form       # ...which the edge breaks
            else:
                assert g[inner].mean() > 0.03, form


@pytest.mark.parametrize("kernel, h_factor", KERNELS)
def test_lattice_orders_in_h(kernel, h_factor):
    """Lattice interior, h/dx fixed, h halved twice. <A> of A = sin 2pi x cos 2pi y falls as h^2
    (measured 3.95x, 3.99x per halving, both kernels); every gradient form gives the same numbers
    there; the gradient of a linear field does not fall at all (the lattice sums' error at this
    h/dx: 0.90% cubic at h = 1.2 dx, 0.031% Gaussian at h = 1.1 dx), so the sine's gradient error
    falls towards that floor (cubic 2.5%, 1.3%, 1.0%; Gaussian 2.3%, 0.61%, 0.18%)."""
    est, lin, sine = [], [], []
    for nside in (32, 64, 128):
        x, h, nb, m, rho, inner = setup(nside, kernel, h_factor)
        k = 2 * np.pi
        A = np.sin(k * x[0]) * np.cos(k * x[1])
        est.append(np.abs(ap.estimate(nb, m, rho, A) - A)[inner].max())
        grads = [ap.gradient(nb, m, rho, x[0].copy(), form) for form in ap.GRADIENT_FORMS]
        for g in grads[1:]:
            np.testing.assert_allclose(g[:, inner], grads[0][:, inner], rtol=0, atol=1e-11)
        lin.append(np.abs(grads[0][0] - 1.0)[inner].max())
        exact = k * np.cos(k * x[0]) * np.cos(k * x[1])
        sine.append(np.abs(ap.gradient(nb, m, rho, A, "symmetric_2")[0] - exact)[inner].max() / k)
    assert 3.7 < est[0] / est[1] < 4.3 and 3.7 < est[1] / est[2] < 4.3
    assert lin[0] > 1e-4 and abs(lin[0] / lin[2] - 1.0) < 0.05
    assert sine[0] > sine[1] > sine[2] > lin[2]


@pytest.mark.parametrize("kernel, h_factor", KERNELS)
def test_linear_field_on_disordered_particles(kernel, h_factor):
    """A = x on [0, 1]^2 at 20% disorder, interior mean |grad A - e_x|. Measured (cubic / Gaussian):
    direct 2.2 / 1.7, symmetric_1 0.096 / 0.075, symmetric_2 0.070 / 0.053, symmetric_3 1.9 / 1.3,
    conservative 4.5 / 3.4: the forms exact for constants are 17-60x closer, and none is exact
    (the others carry A_i sum_j (m_j/rho_j) grad W_ij, noise of order A/h)."""
    x, h, nb, m, rho, inner = setup(48, kernel, h_factor, 0.2)
    err = {}
    for form in ap.GRADIENT_FORMS:
        g = ap.gradient(nb, m, rho, x[0].copy(), form)
        g[0] -= 1.0
        err[form] = np.sqrt((g**2).sum(axis=0))[inner].mean()
    assert 0.02 < err["symmetric_2"] < err["symmetric_1"] < 0.2
    assert min(err["direct"], err["symmetric_3"], err["conservative"]) > 10 * err["symmetric_1"]
