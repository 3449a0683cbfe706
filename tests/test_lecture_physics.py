"""The lecture's 1977 equation of motion and total-energy equation (section 03), against O(N^2)
references and the conservation laws the lecture states for each."""
import numpy as np
import pytest

from sphsim.run.simulation import Forces, Simulation, diagnostics
from sphsim.scene.config import ConfigError, load_scene
from sphsim.scene.toy_star import derive
from sphsim.verify import cases as verify

from conftest import CONFIGS
from helpers import scene, unpermute
from test_collision import run as run_collision
from test_forces import random_state
import naive
import naive_lecture


@pytest.mark.parametrize("kernel, dim", [("cubic_spline", 2), ("wendland_c2", 1)])
def test_pressure_1977_matches_reference(kernel, dim):
    sc = scene(dim=dim, effects=["pressure_1977"], kernel={"kind": kernel, "h": 0.12})
    forces = Forces(sc, derive(sc))
    S0 = random_state(dim, 300, 0.12, seed=dim)
    x0 = S0.x.copy()
    S = forces(S0)
    rho = unpermute(S, S.rho)
    P = sc.eos.k * rho ** (1 + 1 / sc.eos.n)
    acc = naive_lecture.pressure_1977(x0, S0.m, rho, P, 0.12, kernel, dim)
    np.testing.assert_allclose(unpermute(S, S.a), acc, rtol=0, atol=1e-12 * np.abs(acc).max())


def test_total_energy_rate_is_the_lectures_sum():
    """energy.form: total: S.dudt = du/dt + v.a. Its pressure part is term by term the lecture's
    -sum_j m_j (P_i v_j/rho_i^2 + P_j v_i/rho_j^2) . grad_i W_ij; viscosity and mutual gravity add
    their heating and their work v.a (the effects of tests/test_forces.py, so no new compilation)."""
    sc = scene(dim=2, effects=["pressure", "viscosity", "energy", "mutual_gravity"],
               eos={"kind": "ideal_gas", "gamma": 5 / 3}, toy_gravity={"lambda": 1.3}, energy={"form": "total"},
               viscosity={"alpha": 1.0, "beta": 2.0}, kernel={"kind": "cubic_spline", "h": 0.12})
    S0 = random_state(2, 250, 0.12, seed=3)
    S0.u[:] = np.random.default_rng(4).uniform(0.5, 1.5, S0.m.size)
    x0, v0, u0 = S0.x.copy(), S0.v.copy(), S0.u.copy()
    S = Forces(sc, derive(sc))(S0)
    rho = naive.density(x0, S0.m, 0.12, "cubic_spline", 2)
    P = (5 / 3 - 1) * rho * u0
    visc_a, visc_du = naive.viscosity_terms(x0, v0, S0.m, rho, np.sqrt(5 / 3 * P / rho), 0.12, "cubic_spline",
                                            2, 1.0, 2.0)
    gravity = -1.3 * (x0 - ((S0.m * x0).sum(axis=1) / S0.m.sum())[:, None])
    dedt = naive_lecture.total_energy_rate(x0, v0, S0.m, rho, P, 0.12, "cubic_spline", 2) + visc_du \
        + ((visc_a + gravity) * v0).sum(axis=0)
    np.testing.assert_allclose(unpermute(S, S.dudt), dedt, rtol=0, atol=1e-12 * np.abs(dedt).max())
    pairs = dedt - (gravity * v0).sum(axis=0)   # pressure and viscosity: antisymmetric pair sums
    assert abs(np.sum(S0.m * pairs)) < 1e-13 * np.sum(S0.m * np.abs(pairs))


def test_energy_form_is_checked():
    with pytest.raises(ConfigError, match="energy.form: must be one of internal, total"):
        scene(energy={"form": "kinetic"})


def collision_momentum(pressure_effect):
    """Largest |P(t) - P(0)| / sum m|v| and |L(t) - L(0)| / |L(0)| of a small off-axis collision
    (N = 100 + 25, speed 2, impact parameter 0.4, nu = 0, t = 0..1)."""
    sim = Simulation(load_scene(CONFIGS / "collide.yaml", [
        "star1.n=100", "star2.n=25", "collision.relax_time=3", "collision.speed=2",
        "collision.impact_parameter=0.4", "time.t_end=1", f"effects=[{pressure_effect}, mutual_gravity]"]))
    rows = [diagnostics(sim.state, sim.forces)]
    while not sim.finished:
        sim.advance()
        rows.append(diagnostics(sim.state, sim.forces))
    scale = float(np.sum(sim.state.m * np.abs(sim.state.v).sum(axis=0)))
    dp = max(np.hypot(r["momentum_x"] - rows[0]["momentum_x"], r["momentum_y"] - rows[0]["momentum_y"])
             for r in rows) / scale
    L0 = rows[0]["angular_momentum_z"]
    return dp, max(abs(r["angular_momentum_z"] - L0) for r in rows) / abs(L0)


def test_1977_form_loses_momentum_that_1982_keeps():
    """Measured: 1982 form dP 7e-17, dL 3.5e-16; 1977 form dP 4.8e-3, dL 1.0e-2."""
    dp_1982, dl_1982 = collision_momentum("pressure")
    dp_1977, dl_1977 = collision_momentum("pressure_1977")
    assert dp_1982 < 1e-14 and dl_1982 < 1e-12
    assert dp_1977 > 1e6 * max(dp_1982, 1e-17)
    assert dl_1977 > 1e6 * max(dl_1982, 1e-17)


def test_total_energy_form_is_second_order_under_mutual_gravity():
    """The collision of tests/test_collision.py (ideal gas, viscosity, energy, nu = 0, speed 2,
    t = 0..1) with energy.form: total. Only the mutual gravity's work v.a is not a pair sum, so
    the error is the leapfrog's. Measured max |E - E0| / |E0|: dt = 0.004: 2.16e-5, 0.002: 5.44e-6
    (3.96x), 0.001: 1.37e-6 (3.98x); the u-form 1.0e-4, 2.1e-5, 4.7e-6."""
    errors = []
    for dt in (0.004, 0.002):
        _, rows = run_collision(["effects=[pressure, mutual_gravity, viscosity, energy]", "eos.kind=ideal_gas",
                                 "collision.speed=2", "time.t_end=1", f"time.dt={dt}", "energy.form=total"])
        energy = np.array([r["total_energy"] for r in rows])
        errors.append(np.abs(energy - energy[0]).max() / abs(energy[0]))
    assert errors[0] < 5e-5
    assert 3.5 < errors[0] / errors[1] < 4.5


def sod(form, extra=()):
    sim = Simulation(load_scene(CONFIGS / "sod.yaml", [f"energy.form={form}", "output.every=0.2", *extra]))
    _, E = verify.record(sim, lambda S: diagnostics(S, sim.forces)["total_energy"])
    return sim, np.abs(E - E[0]).max() / abs(E[0])


def test_total_energy_form_conserves_a_shock_tube_to_round_off():
    """Pressure, viscosity and energy are all pair terms: with e evolved their sum over particles
    cancels pair by pair. Measured at N_left = 100, dt = 0.001: u-form 8.4e-7, e-form 3.2e-16."""
    sets = ["shock_tube.n_left=100", "time.dt=0.001"]
    assert sod("total", sets)[1] < 1e-13
    assert sod("internal", sets)[1] > 1e-8


def test_sod_under_the_total_energy_form_meets_the_u_form_tolerances(tmp_path):
    """The bounds of tests/test_verify.py at N_left = 400. Measured: density 1.58%, velocity
    6.4%, pressure 1.82%, internal energy 1.23% (u-form: 1.57%, 6.3%, 1.81%, 1.22%)."""
    rows = {r["quantity"]: r["sph"] for r in verify.shock_tube(400, tmp_path, {"energy_form": "total"})}
    bounds = {"density": 0.02, "velocity": 0.08, "pressure": 0.025, "internal energy": 0.016}
    for name, bound in bounds.items():
        assert rows[f"L1 {name} error"] < bound, name
