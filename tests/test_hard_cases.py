"""Hard cases: each must run finite, bounded and physically sane (or stop with a clear reason)."""
import h5py
import numba
import numpy as np
import pytest

from sphsim.engine import kernels
from sphsim.engine.particles import new_particles
from sphsim.run.simulation import Simulation, diagnostics
from sphsim.scene.config import load_scene, scene_from_dict

from conftest import CONFIGS


def build(**sections):
    return Simulation(scene_from_dict(sections))


def with_state(sim, x, v=None, m=None):
    """sim restarted from positions x (3, N) (and velocities, masses), forces evaluated."""
    n = x.shape[1]
    v = np.zeros((3, n)) if v is None else v
    m = np.full(n, sim.state.m[0]) if m is None else m
    sim.state = sim.forces(new_particles(x, v, m, sim.derived.h))
    return sim


def steps(sim, count):
    for _ in range(count):
        sim.advance()
        assert np.isfinite(sim.state.x).all() and np.isfinite(sim.state.v).all()
        assert np.isfinite(sim.state.rho).all() and np.isfinite(sim.state.u).all()
    return sim


@pytest.mark.parametrize("kernel", sorted(kernels.KERNELS))
def test_coincident_particles_in_every_kernel_gradient_and_viscosity(kernel):
    sim = build(dim=2, effects=["pressure", "viscosity", "energy", "mutual_gravity"],
                eos={"kind": "ideal_gas"}, kernel={"kind": kernel, "h": 0.1},
                time={"dt": "auto", "t_end": 10.0}, particles={"n": 8})
    x = np.zeros((3, 8))
    x[0, 4:] = 0.03            # two stacks of four particles at exactly the same positions
    v = np.zeros((3, 8))
    v[0, :4], v[0, 4:] = 0.5, -0.5   # approaching: viscosity sees r = 0 inside each stack
    sim = with_state(sim, x, v)
    steps(sim, 20)
    S = sim.state
    assert np.abs(S.x).max() < 1.0
    assert abs(diagnostics(S, sim.forces)["momentum_x"]) < 1e-14


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("n", [1, 2, 10])
def test_tiny_scenes(dim, n):
    sim = build(dim=dim, particles={"n": n}, time={"dt": 0.04, "t_end": 5.0})
    r0 = np.sqrt((sim.state.x**2).sum(axis=0)).max()
    sim.run_to_end()
    S = sim.state
    assert np.isfinite(S.x).all() and np.abs(S.x).max() < sim.scene.star.radius
    if n == 1:   # a lone particle: only itself in its density, a damped fall to the origin
        assert S.rho[0] == pytest.approx(S.m[0] * sim.forces.wnorm, rel=1e-14)
        assert np.sqrt((S.x**2).sum()) < 0.2 * r0


def test_particle_a_million_radii_away():
    sim = build(dim=2, particles={"n": 300}, time={"dt": 0.04, "t_end": 20.0})
    x = sim.state.x.copy()
    x[0, 0] = 1e6 * 0.75
    sim = with_state(sim, x)
    import tracemalloc

    from sphsim.engine.neighbours.cell_list import build_cells

    tracemalloc.start()   # what binning this state really allocates (counters included)
    try:
        build_cells(sim.state.x, 2, sim.forces.cut)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 400 * 300 * 2 + 20_000   # O(N): a grid over the 1e6 R box would be ~1e13 cells
    steps(sim, 50)
    far = np.flatnonzero(sim.state.ids == 1)[0]   # the particle placed far (index 0, ID 1)
    # It feels only toy gravity and damping: x'' = -lambda x - nu x', never a neighbour.
    assert sim.state.rho[far] == pytest.approx(sim.state.m[far] * sim.forces.wnorm, rel=1e-12)
    assert abs(sim.state.x[0, far]) < 1e6 * 0.75


def test_dense_core_beside_a_normal_star():
    """10^4 particles inside 10^-3 R at 2R from a 300-particle star, dt: auto."""
    sim = build(dim=2, particles={"n": 300}, time={"dt": "auto", "t_end": 20.0})
    rng = np.random.default_rng(5)
    core = np.zeros((3, 10_000))
    core[:2] = 1e-3 * 0.75 * rng.random((2, 10_000))
    core[0] += 1.5
    sim = with_state(sim, np.concatenate([sim.state.x, core], axis=1))
    rho_core = sim.state.rho.max()
    steps(sim, 3)
    S = sim.state
    assert sim.time > 0 and np.abs(S.x).max() < 100.0
    assert S.rho.max() <= 1.01 * rho_core   # the core expands: pressure pushes it apart


def test_mass_ratio_100_to_1_collision():
    sim = Simulation(load_scene(CONFIGS / "collide.yaml", [
        "star1.n=200", "star1.mass=10", "star2.n=20", "star2.mass=0.1", "star2.radius=0.3",
        "collision.relax_time=3", "time.t_end=2", "collision.speed=2"]))
    sim.run_to_end()
    S = sim.state
    assert np.isfinite(S.x).all() and np.abs(S.x).max() < 3.0
    # The engine reorders particles as they move: each one must keep its own mass (star 1's
    # 200 particles of 10/200 with IDs 1-200, star 2's 20 of 0.1/20 after them), which a sum
    # over all of them would not notice.
    by_id = np.argsort(S.ids)
    assert list(S.ids[by_id]) == list(range(1, 221))
    assert np.array_equal(S.m[by_id], np.r_[np.full(200, 10.0 / 200), np.full(20, 0.1 / 20)])


def test_far_too_large_fixed_step_is_reported_and_stays_finite():
    # dt = 1.0 is ~25x the Courant step: the run must say so (it stays finite here; a blow-up
    # would stop with the Courant number, see test_reliability).
    sim = build(dim=2, particles={"n": 400}, damping={"nu": 0.0}, time={"dt": 1.0, "t_end": 10.0})
    warning = sim.courant_warning()
    assert warning and "Courant limit" in warning and "time.dt: auto" in warning
    sim.run_to_end()
    assert np.isfinite(sim.state.x).all()


def test_step_far_past_toy_gravitys_own_timescale_is_reported(tmp_path):
    # lambda = 1e6: the oscillation period 2 pi / sqrt(lambda) = 0.006, the lecture's dt = 0.04
    # is 160x the force_factor / sqrt(lambda) the effect allows. The Courant step does not catch
    # it at t = 0 (the gas starts at rest and cool), so the effect's own limit must.
    sim = build(dim=1, particles={"n": 50}, toy_gravity={"lambda": 1e6}, time={"dt": 0.04, "t_end": 0.04})
    warning = sim.courant_warning()
    assert warning and "own timescales" in warning and "time.dt <= 0.00025" in warning
    lecture = build(dim=2, particles={"n": 100})   # the lecture's collapse: no warning
    assert lecture.courant_warning() is None


def test_long_run_energy_error_stays_bounded():
    """2D, N = 100, nu = 0, dt = 0.02, 10^4 steps (t = 200) of an oscillating star.
    Measured: max |E - E0| / |E0| = 2.1e-4, and 1.1e-4 over the second half: no secular drift."""
    sim = build(dim=2, effects=["pressure", "toy_gravity"], particles={"n": 100},
                time={"dt": 0.02, "t_end": 200.0}, output={"every": 200.0})
    energy = [diagnostics(sim.state, sim.forces)["total_energy"]]
    while not sim.finished:
        sim.advance()
        energy.append(diagnostics(sim.state, sim.forces)["total_energy"])
    error = np.abs(np.array(energy) / energy[0] - 1.0)
    half = len(error) // 2
    assert len(energy) == 10_001
    assert error.max() < 5e-4
    assert error[half:].max() < 2.0 * error[:half].max()


SCENES = {
    "collapse.yaml": ["time.t_end=2"],
    "collapse_1200.yaml": ["time.t_end=1"],
    "collide.yaml": ["star1.n=100", "star2.n=25", "collision.relax_time=2", "time.t_end=0.5"],
    "sod.yaml": ["time.t_end=0.05"],
    "toystar_1d_modes.yaml": ["initial.relax_time=1", "time.t_end=0.5"],
    "toystar_1d_nonlinear.yaml": ["initial.relax_time=1", "time.t_end=0.5"],
    "breathing_2d.yaml": ["particles.n=400", "initial.relax_time=1", "time.t_end=0.3"],
    "gresho.yaml": ["particles.per_side=16", "time.t_end=0.05", "output.every=0.025"],
    "kelvin_helmholtz.yaml": ["particles.per_side=24", "time.t_end=0.05", "output.every=0.025"],
    "sedov_2d.yaml": ["particles.per_side=24", "time.t_end=0.01", "output.every=0.005"],
    "sedov.yaml": ["particles.per_side=10", "time.t_end=0.005", "output.every=0.005"],
    "noh.yaml": ["particles.per_side=24", "time.t_end=0.05", "output.every=0.025"],
    "noh_3d.yaml": ["particles.per_side=10", "time.t_end=0.05", "output.every=0.025"],
    "collide_self_gravity.yaml": ["star1.n=200", "star2.n=150", "collision.relax_time=0.2", "time.t_end=0.1"],
    "polytrope.yaml": ["particles.n=600", "time.t_end=0.1", "output.every=0.05"],
    "evrard.yaml": ["particles.n=600", "time.t_end=0.1", "output.every=0.05"],
}


def run_threads(config, sets, threads, out):
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        return Simulation(load_scene(CONFIGS / config, sets)).run(out)["snapshots"]
    finally:
        numba.set_num_threads(before)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
@pytest.mark.parametrize("config", sorted(SCENES))
def test_every_scene_is_bitwise_identical_on_one_and_two_threads(config, tmp_path):
    assert sorted(p.name for p in CONFIGS.glob("*.yaml")) == sorted(SCENES)   # none forgotten
    one = run_threads(config, SCENES[config], 1, tmp_path / "one")
    two = run_threads(config, SCENES[config], 2, tmp_path / "two")
    assert [p.name for p in one] == [p.name for p in two]
    for a, b in zip(one, two):
        with h5py.File(a) as fa, h5py.File(b) as fb:
            for name in fa["PartType0"]:
                assert np.array_equal(fa["PartType0"][name][()], fb["PartType0"][name][()]), (a.name, name)
