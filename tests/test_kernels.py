"""Kernels: normalisation in 1D/2D/3D, W >= 0, gradient against finite differences, compact support."""
import math

import numpy as np
import pytest

from sphsim.engine import kernels

ALL = sorted(kernels.KERNELS)
# Mass of exp(-q^2)/pi^(d/2) beyond q = 5, where the Gaussian kernel stops (1 - P(d/2, 25)).
GAUSSIAN_TAIL = {1: math.erfc(5.0), 2: math.exp(-25.0),
                 3: math.erfc(5.0) + 10.0 / math.sqrt(math.pi) * math.exp(-25.0)}
SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}   # measure of the unit sphere in d dims


def simpson(y, x):
    """Composite Simpson rule on an odd number of equally spaced points."""
    step = x[1] - x[0]
    return step / 3.0 * (y[0] + y[-1] + 4.0 * y[1:-1:2].sum() + 2.0 * y[2:-1:2].sum())


def f_of(name, dim, q):
    fn = kernels.kernel_function(name, dim)
    return np.array([fn(v)[0] for v in q]), np.array([fn(v)[1] for v in q])


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("name", ALL)
def test_kernel_integrates_to_one(name, dim):
    module = kernels.kernel_module(name)
    # Knots at the kernels' breakpoints (q = 1 and the support) keep Simpson exact to ~1e-12.
    total = 0.0
    edges = [0.0] + [b for b in (1.0,) if b < module.SUPPORT] + [module.SUPPORT]
    for a, b in zip(edges[:-1], edges[1:]):
        q = np.linspace(a, b, 40001)
        f, _ = f_of(name, dim, q[:-1])
        f = np.r_[f, f_of(name, dim, [b - 1e-15])[0]]
        total += simpson(module.SIGMA[dim - 1] * SURFACE[dim] * q ** (dim - 1) * f, q)
    assert total == pytest.approx(1.0 - (GAUSSIAN_TAIL[dim] if name == "gaussian" else 0.0), abs=1e-11)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("name", ALL)
def test_gradient_matches_finite_difference(name, dim):
    module = kernels.kernel_module(name)
    q = np.linspace(0.013, module.SUPPORT * 0.97, 97)
    eps = 1e-6
    f, g = f_of(name, dim, q)
    fd = (f_of(name, dim, q + eps)[0] - f_of(name, dim, q - eps)[0]) / (2 * eps)
    np.testing.assert_allclose(g * q, fd, rtol=1e-6, atol=1e-8)
    assert np.all(f >= 0.0)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("name", ALL)
def test_compact_support(name, dim):
    module = kernels.kernel_module(name)
    f, g = f_of(name, dim, [module.SUPPORT, module.SUPPORT * (1 + 1e-12), module.SUPPORT + 1.0, 1e3])
    assert np.all(f == 0.0) and np.all(g == 0.0)
    inside, _ = f_of(name, dim, [0.0, module.SUPPORT * 0.5])
    assert np.all(inside > 0.0)


def test_truncated_gaussian_normalisation_matches_reference_table():
    # ../shared/reference/physics.md section 3, the q_c = 3 row.
    sigma = kernels.kernel_module("truncated_gaussian").SIGMA
    np.testing.assert_allclose(sigma, [0.564202047051, 0.318349173593, 0.179666148218], rtol=1e-11)


def test_gradient_is_finite_at_zero_separation():
    for name in ALL:
        for dim in (1, 2, 3):
            f, g = kernels.kernel_function(name, dim)(0.0)
            assert math.isfinite(g) and f > 0.0


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("name", ["wendland_c2", "wendland_c4", "wendland_c6"])
def test_wendland_normalisation_by_adaptive_quadrature(name, dim):
    # An independent integrator (scipy's adaptive quad, not the Simpson rule above) of
    # SIGMA S_d q^(d-1) f(q) over the support: the Dehnen & Aly sigma / 2^d come out as exactly 1.
    from scipy.integrate import quad

    module = kernels.kernel_module(name)
    fn = kernels.kernel_function(name, dim)
    total, err = quad(lambda q: SURFACE[dim] * q ** (dim - 1) * fn(q)[0], 0.0, module.SUPPORT,
                      epsabs=1e-13, epsrel=1e-13)
    assert module.SIGMA[dim - 1] * total == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("name", ["wendland_c4", "wendland_c6"])
def test_wendland_eta_matches_the_spline_width(name):
    # ETA (variable h) gives the kernel the standard deviation M4 has at eta = 1.2 (in 3D, 2%).
    from scipy.integrate import quad

    def width(kernel):
        fn = kernels.kernel_function(kernel, 3)
        moment = lambda p: quad(lambda q: q ** p * fn(q)[0], 0.0, 2.0, points=[1.0])[0]
        return math.sqrt(moment(4) / moment(2))

    eta = kernels.kernel_module(name).ETA
    assert eta * width(name) == pytest.approx(1.2 * width("cubic_spline"), rel=0.02)


def _relaxed_lattice(kind, neighbours, t_end=15.0):
    """A perturbed square lattice (spacing a, offsets up to 0.1a) filling the 2D toy star's disc,
    relaxed with damping into the star at a fixed h holding `neighbours` inside the support."""
    from helpers import perturbed_disc, scene
    from sphsim.engine.particles import new_particles
    from sphsim.run.simulation import Simulation

    radius = 0.75
    pts = perturbed_disc(radius, 900, seed=1)
    n = pts.shape[1]
    sim = Simulation(scene(dim=2, effects=["pressure", "toy_gravity", "damping"], particles={"n": n},
                           kernel={"kind": kind, "neighbours": neighbours},
                           time={"t_end": t_end, "dt": "auto"}, output={"every": t_end}))
    x = np.zeros((3, n))
    x[:2] = pts
    sim.state = sim.forces(new_particles(x, np.zeros((3, n)), np.full(n, 2.0 / n), sim.derived.h))
    return sim.run_to_end()


def nearest_over_spacing(S, inside=0.6 * 0.75):
    """Each inner particle's nearest-neighbour distance over its local spacing sqrt(m/rho)."""
    r = np.hypot(S.x[0], S.x[1])
    d = np.hypot(S.x[0][:, None] - S.x[0], S.x[1][:, None] - S.x[1])
    np.fill_diagonal(d, np.inf)
    inner = r < inside
    return d.min(axis=1)[inner] / np.sqrt(S.m / S.rho)[inner]


def test_wendland_kernels_do_not_pair_at_120_neighbours_where_the_cubic_spline_does():
    # The pairing instability (Dehnen & Aly 2012): B-splines at large neighbour counts pull
    # particles into pairs; Wendland kernels keep them apart. Measured here (N = 890, 2D,
    # t = 15, ~520 inner particles): cubic spline 92% of inner particles closer than half their
    # spacing to another (median 0.03 spacings), wendland_c4 / c6 none (closest 0.71 / 0.72,
    # median 0.94 / 0.93).
    spline = nearest_over_spacing(_relaxed_lattice("cubic_spline", 120))
    assert np.mean(spline < 0.5) > 0.5
    for kind in ("wendland_c4", "wendland_c6"):
        ratio = nearest_over_spacing(_relaxed_lattice(kind, 120))
        assert ratio.min() > 0.5 and np.median(ratio) > 0.85, kind


BRANCH_FREE = [(name, dim) for name in ALL for dim in (1, 2, 3)
               if kernels.function_name(kernels.kernel_module(name), dim, every_candidate=True)
               != kernels.function_name(kernels.kernel_module(name), dim)]


@pytest.mark.parametrize(("name", "dim"), BRANCH_FREE)
def test_branch_free_forms_give_the_kernels_values(name, dim):
    """A kernel's branch-free form (fixed-h loops use it) agrees with its own to round-off, at the
    shell boundaries and at q = 0 included, and is exactly 0 beyond the support."""
    module = kernels.kernel_module(name)
    plain = kernels.function_name(module, dim)
    every = kernels.function_name(module, dim, every_candidate=True)
    q = np.r_[0.0, 1e-9, np.linspace(0.0, module.SUPPORT * 1.5, 3001), 1.0, module.SUPPORT]
    for v in q:
        f, g = getattr(module, plain)(v)
        fa, ga = getattr(module, every)(v)
        assert fa == pytest.approx(f, rel=1e-12, abs=1e-15) and ga == pytest.approx(g, rel=1e-12, abs=1e-15), v
        if v >= module.SUPPORT:
            assert fa == 0.0 and ga == 0.0


def test_the_branch_free_form_where_a_loop_vectorises_the_plain_one_elsewhere():
    """Fixed h in 2D/3D: the density loop and a force loop without a signal speed take w_dwq_all;
    a force loop with one (viscosity: scalar anyway), 1D, and variable h take w_dwq."""
    from sphsim.engine.scheme import generate_source

    def kernels_called(*args):
        source = generate_source(*args)
        imported = {line.split()[-1]: line.split()[3] for line in source.splitlines()
                    if line.startswith("from sphsim.engine.kernels")}
        return [imported[line.split("=")[1].split("(")[0].strip()] for line in source.splitlines()
                if line.strip().startswith(("w, g = kernel", "wj, gj = kernel"))]

    assert kernels_called("cubic_spline", 2, ["pressure"], "polytropic") == ["w_dwq_all", "w_dwq_all"]
    assert kernels_called("cubic_spline", 3, ["pressure", "viscosity"], "polytropic") == ["w_dwq_all", "w_dwq"]
    assert kernels_called("cubic_spline", 1, ["pressure"], "polytropic") == ["w_dwq", "w_dwq"]
    assert set(kernels_called("cubic_spline", 2, ["pressure", "variable_h"], "polytropic")) == {"w_dwq"}
