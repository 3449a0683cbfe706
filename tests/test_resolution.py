"""kernel.neighbours: the target mean neighbour count sets h (fixed) and eta (variable h)."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from helpers import perturbed_disc, scene
from sphsim.scene import resolution
from sphsim.scene.config import ConfigError
from sphsim.scene.registry import scene_module


def mean_count(x, radius, inner):
    """Mean number of other particles within `radius` (a number or one per particle) of the
    particles flagged `inner` (x: (d, N))."""
    tree = cKDTree(x.T)
    radius = np.broadcast_to(radius, x.shape[1])
    counts = [len(tree.query_ball_point(x[:, i], radius[i])) - 1 for i in np.flatnonzero(inner)]
    return np.mean(counts)


@pytest.mark.parametrize("dim,kind,target", [(1, "wendland_c4", 20), (2, "wendland_c4", 60),
                                              (3, "cubic_spline", 100), (2, "wendland_c6", 150)])
def test_fixed_h_holds_the_asked_neighbour_count(dim, kind, target):
    # The random cloud at t = 0 (uniform at the scene's mean density); particles further than the
    # support from the edge, so none has its support cut by it.
    sc = scene(dim=dim, particles={"n": 8000}, kernel={"kind": kind, "h": 0.01, "neighbours": target})
    module = scene_module("toy_star")
    derived = module.derive(sc)
    S, _ = module.initial_state(sc, derived, relax=None)   # a cloud at t = 0: nothing to relax
    support = 2.0 * derived.h
    x = S.x[:dim]
    inner = np.linalg.norm(x, axis=0) < 0.75 - support
    assert mean_count(x, support, inner) == pytest.approx(target, rel=0.05)


def test_variable_h_holds_the_asked_neighbour_count():
    # h_i solved with the density on a perturbed square lattice (offsets up to 0.1 spacing) filling
    # the 2D star's disc: the mean count inside each inner particle's own support 2 h_i is the
    # target. (A Poisson cloud would not do: its rho_i carries the self term m W(0) on top of the
    # mean, 9/N_ngb of it for wendland_c4, and comes out ~11% short.)
    from sphsim.engine.particles import new_particles
    from sphsim.run.simulation import Simulation

    target, radius = 60, 0.75
    pts = perturbed_disc(radius, 3000, seed=3)
    n = pts.shape[1]
    sim = Simulation(scene(dim=2, effects=["pressure", "toy_gravity", "variable_h"], particles={"n": n},
                           kernel={"kind": "wendland_c4", "neighbours": target}, time={"t_end": 0.01}))
    assert sim.parameters()["variable_h.eta"] == pytest.approx(resolution.eta_for(target, "wendland_c4", 2))
    x = np.zeros((3, n))
    x[:2] = pts
    S = sim.forces(new_particles(x, np.zeros((3, n)), np.full(n, 2.0 / n), sim.derived.h))
    inner = np.hypot(S.x[0], S.x[1]) < radius - 4.0 * np.median(S.h)
    assert mean_count(S.x[:2], 2.0 * S.h, inner) == pytest.approx(target, rel=0.03)


def test_auto_follows_the_law_and_is_recorded():
    from sphsim.scene.load import resolved_parameters

    for dim, n in ((1, 100), (2, 400), (2, 6400), (3, 1000)):
        sc = scene(dim=dim, particles={"n": n}, kernel={"kind": "wendland_c4", "neighbours": "auto"})
        count = resolution.target(sc)
        assert count == pytest.approx(resolution.AUTO_COEFFICIENT[dim - 1] * n ** resolution.AUTO_EXPONENT)
        params = resolved_parameters(sc)
        assert params["kernel.neighbours"] == pytest.approx(count)
        assert params["kernel.neighbours_rule"] == "auto" and params["kernel.h_rule"] == "kernel.neighbours"
    # It grows with N: 16x the particles, 2x the neighbours.
    grow = [resolution.target(scene(dim=2, particles={"n": n}, kernel={"kind": "wendland_c4", "neighbours": "auto"}))
            for n in (400, 6400)]
    assert grow[1] / grow[0] == pytest.approx(2.0)


def test_neighbours_win_over_kernel_h_and_none_leaves_h_alone():
    kernel = {"kind": "cubic_spline", "h": 0.05}
    a = scene_module("toy_star").derive(scene(particles={"n": 400}, kernel={**kernel, "neighbours": 40}))
    b = scene_module("toy_star").derive(scene(particles={"n": 400}, kernel=kernel))
    assert b.h == 0.05 and a.h == pytest.approx(0.375 * np.sqrt(40 / 400))   # (R/2) sqrt(K/N)


@pytest.mark.parametrize("value,message", [
    (-3, "kernel.neighbours: must be at least 2, 'auto' or 'none' (got -3)"),
    (1, "kernel.neighbours: must be at least 2, 'auto' or 'none' (got 1)"),
    ("lots", "kernel.neighbours: expected a number, 'auto' or 'none', got 'lots'"),
    (True, "kernel.neighbours: expected a number, 'auto' or 'none', got True"),
    ([30], "kernel.neighbours: expected a number, 'auto' or 'none', got [30]"),
    (500, "kernel.neighbours: must be below the particle count 100 (got 500)"),
])
def test_bad_neighbour_counts_are_refused_with_one_line(value, message):
    with pytest.raises(ConfigError) as err:
        scene(particles={"n": 100}, kernel={"neighbours": value})
    assert str(err.value) == message and "\n" not in str(err.value)


def test_neighbours_and_an_explicit_eta_are_refused_together():
    with pytest.raises(ConfigError, match="kernel.neighbours: sets variable_h.eta, which is also given"):
        scene(effects=["pressure", "variable_h"], kernel={"neighbours": 40}, variable_h={"eta": 1.2})


def test_cli_refuses_a_bad_count_with_one_line(tmp_path):
    from click.testing import CliRunner
    from sphsim.cli import main

    result = CliRunner().invoke(main, ["run", "collapse", "--set", "kernel.neighbours=0",
                                       "-o", str(tmp_path / "out")])
    assert result.exit_code == 2 and not (tmp_path / "out").exists()
    assert result.output.strip().splitlines() == ["Error: kernel.neighbours: must be at least 2, 'auto' or 'none' (got 0)"]
