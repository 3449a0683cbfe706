"""kernel.gradient: iad, the integral approach's corrected gradients (Garcia-Senz et al. 2012;
Rosswog 2015's conservative IAD0 form): the matrices and forces against O(N^2) NumPy references,
a linear velocity field's gradient exact to round-off, momentum and energy conserved, one and
two threads bitwise, and nothing of it in a scene that does not name it."""
import numba
import numpy as np
import pytest

import sphsim
from sphsim.engine.forces import Forces
from sphsim.engine.particles import new_particles
from sphsim.engine.scheme import generate_source
from sphsim.scene.registry import derive

import naive

N = 300
KERNEL = "wendland_c4"


def evaluated(effects, x, v, gradient="iad", u=None, **sets):
    """(forces, the evaluated state) of the Gresho box's settings with these effects and particles."""
    scene = sphsim.load_scene("gresho", {"particles.per_side": 16, "effects": effects, "kernel.gradient": gradient,
                                         "kernel.kind": KERNEL, "kernel.h_factor": 1.3, "viscosity_switch.velocity": "pairwise",
                                         **sets})
    derived = derive(scene)
    forces = Forces(scene, derived)
    n = x.shape[1]
    u = np.linspace(1.0, 3.0, n) if u is None else u
    return forces, forces(new_particles(x, v, np.full(n, 1.0 / n), derived.h, u=u))


def random_state(seed, lo=0.0, hi=1.0):
    rng = np.random.default_rng(seed)
    x = np.zeros((3, N))
    x[:2] = rng.uniform(lo, hi, (2, N))
    v = np.zeros_like(x)
    v[:2] = rng.normal(size=(2, N))
    return x, v


def corrected_pass(forces, S, dim=2):
    """(S re-evaluated, C as (N, dim, dim), div v, |curl v|, grad v as (N, dim, dim)) from the
    generated corrected_gradients (C stores its upper triangle, a row per entry)."""
    S, geometry = forces.smoothing.density(forces.module, S, (), None)
    n = S.m.size
    C, divv, curl, gradv = np.empty((dim * (dim + 1) // 2, n)), np.empty(n), np.empty(n), np.zeros((9, n))
    forces.module.corrected_gradients(S, *geometry[:forces._structure], forces._sigma, C, divv, curl, gradv)
    full = np.empty((n, dim, dim))
    for row, (a, b) in enumerate((a, b) for a in range(dim) for b in range(a, dim)):
        full[:, a, b] = full[:, b, a] = C[row]
    return S, full, divv, curl, gradv.reshape(3, 3, n)[:dim, :dim].transpose(2, 0, 1)


# A scene of each dimension to take the loops from, with an h that gives a random set of N
# particles in the middle of the box a few dozen neighbours or more (1D: the Sod tube, open; 3D:
# the Sedov box)
SCENES = {1: ("sod", {"kernel.h": 0.05}), 3: ("sedov", {"kernel.h": 0.15, "particles.per_side": 8})}


def evaluated_in(dim, effects, x, v):
    """(forces, the evaluated state) in `dim` dimensions, with the corrected gradients."""
    if dim == 2:
        return evaluated(effects, x, v)
    name, sets = SCENES[dim]
    scene = sphsim.load_scene(name, {**sets, "effects": effects, "kernel.kind": KERNEL, "kernel.gradient": "iad"})
    derived = derive(scene)
    forces = Forces(scene, derived)
    return forces, forces(new_particles(x, v, np.full(N, 1.0 / N), derived.h, u=np.linspace(1.0, 3.0, N)))


@pytest.mark.parametrize("variable_h", [False, True])
def test_the_matrices_equal_the_pair_sum(variable_h):
    effects = ["pressure", "viscosity_switch", "energy"] + (["variable_h"] if variable_h else [])
    forces, S = evaluated(effects, *random_state(3))
    S, C, _, _, _ = corrected_pass(forces, S)
    reference = naive.iad_matrices(S.x, S.m, S.rho, S.h, KERNEL, 2, forces.box.period)
    np.testing.assert_allclose(C, reference, rtol=0, atol=1e-12 * np.abs(reference).max())


@pytest.mark.parametrize("dim, variable_h", [(1, False), (2, False), (2, True), (3, False), (3, True)])
def test_a_linear_velocity_field_has_its_exact_gradient(dim, variable_h):
    """v = A x + b on a disordered set (in the middle of the box, so no images): the corrected
    grad v is A, div v its trace and curl v its antisymmetric part, to round-off, in 1D, 2D, 3D."""
    effects = ["pressure", "viscosity_switch", "energy"] + (["variable_h"] if variable_h else [])
    rng = np.random.default_rng(4)
    x = np.zeros((3, N))
    x[:dim] = rng.uniform(0.25, 0.75, (dim, N)) - (0.5 if dim == 3 else 0.0)
    A = np.array([[0.7, -1.9, 0.5], [2.3, -0.4, 1.2], [-0.6, 0.8, 0.3]])[:dim, :dim]
    v = np.zeros_like(x)
    v[:dim] = A @ x[:dim] + np.array([[0.3], [-1.1], [0.2]])[:dim]
    forces, S = evaluated_in(dim, effects, x, v)
    S, _, divv, curl, gradv = corrected_pass(forces, S, dim)
    tol = 1e-12 * np.abs(A).max()
    np.testing.assert_allclose(gradv, np.broadcast_to(A, gradv.shape), rtol=0, atol=tol)
    np.testing.assert_allclose(divv, np.trace(A), rtol=0, atol=tol)
    spin = A - A.T
    np.testing.assert_allclose(curl, np.sqrt((spin[np.triu_indices(dim, 1)] ** 2).sum()), rtol=0, atol=tol)


def test_the_standard_gradient_of_a_linear_field_is_not_exact():
    """The same set with the standard gradient: its zeroth-order error, which the correction removes."""
    effects = ["pressure", "viscosity_switch", "energy"]
    x, _ = random_state(4, 0.25, 0.75)
    A = np.array([[0.7, -1.9], [2.3, -0.4]])
    v = np.zeros_like(x)
    v[:2] = A @ x[:2]
    standard, S = evaluated(effects, x, v, gradient="standard")
    S, geometry = standard.smoothing.density(standard.module, S, (), None)
    divv = np.empty(N)
    standard.module.velocity_gradients(S, *geometry[:standard._structure], standard._sigma, divv, np.empty(N))
    assert np.abs(divv - np.trace(A)).max() > 1e-2   # the zeroth-order error the correction removes


@pytest.mark.parametrize("variable_h", [False, True])
def test_forces_equal_the_iad0_pair_sum_and_conserve_momentum_and_energy(variable_h):
    """Pressure, energy and viscosity with the corrected gradients, across the periodic faces."""
    effects = ["pressure", "viscosity", "energy"] + (["variable_h"] if variable_h else [])
    forces, S = evaluated(effects, *random_state(5))
    scene = sphsim.load_scene("gresho", {"particles.per_side": 16})
    acc, dudt = naive.iad_terms(S.x, S.v, S.m, S.rho, S.P, S.cs, S.h, KERNEL, 2, scene.viscosity.alpha,
                                scene.viscosity.beta, forces.box.period)
    np.testing.assert_allclose(S.a, acc, rtol=0, atol=1e-12 * np.abs(acc).max())
    np.testing.assert_allclose(S.dudt, dudt, rtol=0, atol=1e-12 * np.abs(dudt).max())
    momentum = (S.m * S.a).sum(axis=1)
    assert np.abs(momentum).max() < 1e-14 * (S.m * np.abs(S.a)).sum()
    power = (S.m * (np.einsum("ki,ki->i", S.v, S.a) + S.dudt)).sum()
    assert abs(power) < 1e-14 * (S.m * (np.abs(S.v * S.a).sum(axis=0) + np.abs(S.dudt))).sum()


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
@pytest.mark.parametrize("variable_h", [False, True])
def test_one_and_two_threads_give_the_same_bits(variable_h):
    effects = ["pressure", "viscosity_switch", "energy"] + (["variable_h"] if variable_h else [])
    x, v = random_state(6)
    before = numba.get_num_threads()
    states = []
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            forces, S = evaluated(effects, x, v)
            S = forces(S.__class__(*[arr.copy() for arr in S]), dt=1e-3)   # a second pass: alpha from div v
            states.append(S)
    finally:
        numba.set_num_threads(before)
    for name in ("a", "dudt", "vsig", "rho", "h"):
        assert np.array_equal(getattr(states[0], name), getattr(states[1], name)), name


def test_a_scene_that_does_not_name_it_has_none_of_it():
    """The standard module is the one it always was: no corrected pass, no matrices, grad-h kept."""
    for effects in (["pressure", "toy_gravity", "damping"], ["pressure", "viscosity_switch", "energy", "variable_h"]):
        standard = generate_source("cubic_spline", 2, effects, "polytropic")
        assert standard == generate_source("cubic_spline", 2, effects, "polytropic", gradient="standard")
        assert "corrected" not in standard and "C[" not in standard
    iad = generate_source("cubic_spline", 2, ["pressure", "variable_h"], "polytropic", gradient="iad")
    assert "term_corrected as term" in iad and "S.omega[i]" not in iad.split("def equation_of_state")[1].split("@jit")[0]


def test_an_unknown_gradient_is_one_clear_error():
    with pytest.raises(sphsim.ConfigError, match="kernel.gradient.*standard, iad"):
        sphsim.load_scene("gresho", {"kernel.gradient": "crk"})


def reconstructed_viscosity(S, alpha, beta, period):
    """O(N^2) reference of the viscosity on reconstructed velocities (viscosity.monaghan_reconstructed)."""
    x, v, m, rho, h, cs = S.x, S.v, S.m, S.rho, S.h, S.cs
    dx, r = naive.pair_geometry(x, 2, period)
    G_i = naive.iad_gradients(x, m, rho, h, KERNEL, 2, period)
    C = naive.iad_matrices(x, m, rho, h, KERNEL, 2, period)
    dv = v[:2, :, None] - v[:2, None, :]
    grad = np.empty((x.shape[1], 2, 2))   # grad v_i = (sum_j V_j (v_j - v_i) (x_j - x_i)^T W_ij) C_i
    for i in range(x.shape[1]):
        w, _ = naive.kernel_values(KERNEL, 2, r[i], h[i])
        grad[i] = np.einsum("j,aj,bj->ab", m / rho * w, dv[:, i], dx[:, i]) @ C[i]
    ri, rj = np.einsum("iac,cij->aij", grad, dx), np.einsum("jac,cij->aij", grad, dx)
    ni, nj = (ri * dx).sum(axis=0), (rj * dx).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = np.where(ni * nj > 0, 4 * ni * nj / (ni + nj) ** 2, 0.0)
    vr = ((dv - 0.5 * phi * (ri + rj)) * dx).sum(axis=0)
    h_ij = 0.5 * (h[:, None] + h[None, :])
    mu = h_ij * vr / (r**2 + 0.01 * h_ij**2)
    with np.errstate(invalid="ignore", divide="ignore"):
        pi = np.where(vr < 0, (-alpha * 0.5 * (cs[:, None] + cs[None, :]) * mu + beta * mu**2)
                      / (0.5 * (rho[:, None] + rho[None, :])), 0.0)
    G_mean = 0.5 * (G_i - G_i.transpose(0, 2, 1))
    acc = np.zeros_like(x)
    acc[:2] = -(m * pi * G_mean).sum(axis=2)
    return acc, 0.5 * (m * pi * (dv * G_mean).sum(axis=0)).sum(axis=1)


RECONSTRUCTED = {"viscosity_switch.velocity": "reconstructed", "viscosity_switch.alpha_min": 1.0}


def test_the_reconstructed_viscosity_equals_its_pair_sum_and_conserves():
    forces, S = evaluated(["viscosity_switch"], *random_state(7), **RECONSTRUCTED)
    acc, dudt = reconstructed_viscosity(S, 1.0, 2.0, forces.box.period)
    np.testing.assert_allclose(S.a, acc, rtol=0, atol=1e-12 * np.abs(acc).max())
    np.testing.assert_allclose(S.dudt, dudt, rtol=0, atol=1e-12 * np.abs(dudt).max())
    assert np.abs((S.m * S.a).sum(axis=1)).max() < 1e-14 * (S.m * np.abs(S.a)).sum()
    power = (S.m * (np.einsum("ki,ki->i", S.v, S.a) + S.dudt)).sum()
    assert abs(power) < 1e-14 * (S.m * (np.abs(S.v * S.a).sum(axis=0) + np.abs(S.dudt))).sum()


def test_the_reconstructed_viscosity_leaves_a_linear_flow_alone():
    """v = A x (a shearing, converging flow): pairwise, alpha = 1 brakes it; reconstructed at the
    midpoints every pair's velocities agree, so no force but round-off."""
    x, _ = random_state(8, 0.25, 0.75)
    v = np.zeros_like(x)
    v[:2] = np.array([[-0.8, 1.5], [0.4, -0.6]]) @ (x[:2] - 0.5)
    _, pairwise = evaluated(["viscosity_switch"], x, v, **{"viscosity_switch.alpha_min": 1.0})
    _, reconstructed = evaluated(["viscosity_switch"], x, v, **RECONSTRUCTED)
    assert np.abs(reconstructed.a).max() < 1e-10 * np.abs(pairwise.a).max()


def test_reconstruction_without_the_corrected_gradients_is_one_clear_error():
    scene = sphsim.load_scene("gresho", {"viscosity_switch.velocity": "reconstructed", "kernel.gradient": "standard"})
    with pytest.raises(sphsim.ConfigError, match="kernel.gradient: iad"):
        Forces(scene, derive(scene))
