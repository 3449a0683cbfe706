"""Adaptive time step: the Courant and force criteria, and what they buy."""
import numpy as np
import pytest

from sphsim.engine.integrators import courant_dt, force_dt
from sphsim.run.simulation import Simulation

from helpers import scene
from test_collapse import settled_error


def test_courant_step_is_cfl_h_over_the_sound_speed_at_rest():
    sim = Simulation(scene(dim=2, particles={"n": 300}, time={"dt": "auto", "cfl": 0.25}))
    S = sim.state
    assert courant_dt(S, 0.25) == pytest.approx(0.25 * sim.derived.h / S.cs.max(), rel=1e-12)
    a_max = np.sqrt((S.a**2).sum(axis=0)).max()
    assert force_dt(S, 0.25) == pytest.approx(0.25 * np.sqrt(sim.derived.h / a_max))


def test_signal_speed_includes_the_approach_speed_under_viscosity():
    base = dict(dim=2, particles={"n": 200}, time={"dt": "auto"})
    still = Simulation(scene(effects=["pressure", "viscosity"], **base))
    moving = Simulation(scene(effects=["pressure", "viscosity"], **base))
    moving.state.v[:2] = -moving.state.x[:2] * 5.0   # converging flow
    moving.state = moving.forces(moving.state)
    assert moving.courant_dt() < 0.5 * still.courant_dt()


def test_auto_dt_rescues_the_1d_collapse_that_the_lecture_dt_breaks():
    """1D, N = 400, where dt = 0.04 is ~9x the Courant step. Measured L1 profile error:
    dt = 0.04: 41%; dt: auto: 0.013%."""
    assert settled_error(1, 400, "auto") < 0.002
    assert settled_error(1, 400, 0.04) > 0.1


def test_steps_land_on_output_times_with_auto_dt():
    sim = Simulation(scene(dim=2, particles={"n": 100}, time={"dt": "auto", "t_end": 1.0},
                           output={"every": 0.25}))
    landed = []
    while not sim.finished:
        _, lands = sim.advance()
        if lands:
            landed.append(sim.time)
    assert landed == [0.25, 0.5, 0.75, 1.0]


def test_auto_dt_resolves_the_potential_even_when_h_is_huge():
    """A lone 1D particle (h = 4.3 from the N rule at N = 1): Courant and force criteria alone
    allowed dt = 1 and missed its damped oscillation; effects' own timescales (0.25/sqrt(lambda),
    0.25/nu) now bound the step. Exact: x'' = -lambda x - nu x'. Measured |x - x_exact| at t = 5:
    0.56% of x(0) (44% with the step of 1 the other criteria allowed)."""
    sim = Simulation(scene(dim=1, particles={"n": 1}, time={"dt": "auto", "t_end": 5.0}))
    x0, lam, nu = sim.state.x[0, 0], sim.derived.lam, 1.0
    sim.run_to_end()
    w = np.sqrt(lam - nu**2 / 4)
    exact = x0 * np.exp(-nu * 5 / 2) * (np.cos(w * 5) + nu / (2 * w) * np.sin(w * 5))
    assert sim.state.x[0, 0] == pytest.approx(exact, abs=1e-2 * abs(x0))
    assert sim.step >= 5 / (0.25 / np.sqrt(lam))
