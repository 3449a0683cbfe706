"""Conservation: momentum without external forces; the centre of mass under toy gravity + damping."""
import numpy as np

from sphsim.run.simulation import Simulation

from helpers import scene


def test_total_momentum_stays_at_round_off_with_pressure_only():
    sim = Simulation(scene(dim=2, effects=["pressure"], particles={"n": 300, "seed": 1},
                           time={"dt": 0.005, "t_end": 1.0}))
    rng = np.random.default_rng(0)
    sim.state.v[:2] = rng.normal(size=(2, 300))
    p0 = (sim.state.m * sim.state.v).sum(axis=1)
    scale = float(np.sum(sim.state.m * np.abs(sim.state.v).max()))
    drift = []
    for _ in range(200):
        sim.advance()
        drift.append(np.abs((sim.state.m * sim.state.v).sum(axis=1) - p0).max())
    # Pairwise-antisymmetric forces: only round-off, far below the momentum scale.
    assert max(drift) < 1e-13 * scale
    assert np.abs(sim.state.a).max() > 1.0   # the pressure forces were not trivially zero


def kdk_oscillator(x, v, lam, nu, dt, steps):
    """The same kick-drift-kick, velocity predictor included, on x'' = -lam x - nu x'."""
    a = -lam * x - nu * v
    out = []
    for _ in range(steps):
        v_half = v + 0.5 * dt * a
        x = x + dt * v_half
        a = -lam * x - nu * (v_half + 0.5 * dt * a)
        v = v_half + 0.5 * dt * a
        out.append((x, v))
    return out


def test_centre_of_mass_follows_the_damped_oscillator():
    sim = Simulation(scene(dim=2, particles={"n": 200}, time={"dt": 0.02}))
    S = sim.state
    S.x[0] += 0.3
    S.v[1] += 0.5
    sim.state = sim.forces(S)   # accelerations for the shifted, moving cloud
    S = sim.state
    M = S.m.sum()
    x0, v0 = (S.m * S.x).sum(axis=1) / M, (S.m * S.v).sum(axis=1) / M
    lam, nu = sim.derived.lam, sim.scene.damping.nu
    expected = kdk_oscillator(x0, v0, lam, nu, 0.02, 300)
    for x_ref, v_ref in expected:
        sim.advance()
        S = sim.state
        np.testing.assert_allclose((S.m * S.x).sum(axis=1) / M, x_ref, atol=1e-12)
        np.testing.assert_allclose((S.m * S.v).sum(axis=1) / M, v_ref, atol=1e-12)
    assert abs(expected[50][0][0]) > 0.01   # the centre of mass really moved
