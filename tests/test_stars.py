"""Stars under self-gravity: the polytrope and Evrard starts against their exact mass profiles
and potential energies, momentum and energy of short runs, resume bitwise, the 1D/2D refusal."""
import h5py
import numpy as np
import pytest

import sphsim
from sphsim.analysis import self_gravity as exact
from sphsim.engine.forces import Forces
from sphsim.scene.registry import derive, scene_module

from helpers import cli


def start(name, **overrides):
    scene = sphsim.load_scene(name, overrides)
    derived = derive(scene)
    S, _ = scene_module(scene.scene).initial_state(scene, derived, relax=None)
    return scene, derived, S


@pytest.mark.parametrize("name, fraction", [("polytrope", exact.polytrope_mass_fraction),
                                            ("evrard", lambda r, R: np.clip(r / R, 0, 1) ** 2)])
def test_start_follows_the_exact_mass_profile(name, fraction):
    scene, _, S = start(name, **{"particles.n": 4000})
    r = np.sort(np.sqrt((S.x ** 2).sum(axis=0)))
    shells = np.unique(np.round(r, 12))   # a lattice's shells hold many particles at one radius
    below = np.searchsorted(r, shells - 1e-12, side="left") / r.size      # mass fraction inside each shell
    through = np.searchsorted(r, shells + 1e-12, side="right") / r.size   # and with it
    wanted = fraction(shells, scene.star.radius)
    assert S.m.sum() == pytest.approx(1.0) and np.ptp(S.m) == 0.0
    assert np.all(wanted > below - 0.005) and np.all(wanted < through + 0.005)
    assert r[-1] <= scene.star.radius


def test_evrard_start_has_the_exact_potential_energy():
    scene, derived, S = start("evrard", **{"particles.n": 4000})
    forces = Forces(scene, derived)
    S = forces(S)
    # softening by h takes a little binding from the cusp: within 2% at N = 4000, 1% at 1e5 (docs)
    assert forces.potential_energy(S) == pytest.approx(exact.evrard_potential_energy(1.0, 1.0, 1.0), rel=0.02)


def test_short_run_conserves_momentum_to_round_off_and_energy(tmp_path):
    scene = sphsim.load_scene("evrard", {"particles.n": 400, "time.t_end": 0.4, "output.every": 0.2,
                                         "gravity.method": "direct"})
    sim = sphsim.Simulation(scene)
    sim.run(tmp_path / "run")
    S = sim.state
    momentum = np.abs((S.m * S.v).sum(axis=1)).max()
    assert momentum < 1e-14 * (S.m * np.abs(S.v).sum(axis=0)).sum()
    rows = np.genfromtxt(tmp_path / "run" / "diagnostics.csv", delimiter=",", names=True)
    total = rows["total_energy"]
    assert np.abs(rows["potential_energy"]).min() > 0.5   # the potential is in the diagnostics
    # 0.09% here; without variable h's softening correction 0.34% (and 4.4% by t = 1)
    assert np.abs(total - total[0]).max() < 1.5e-3 * abs(total[0])


def test_a_resumed_self_gravity_run_is_bitwise_the_uninterrupted_one(tmp_path):
    scene = sphsim.load_scene("polytrope", {"particles.n": 500, "time.t_end": 0.3, "output.every": 0.1})
    sphsim.Simulation(scene).run(tmp_path / "full")
    out = tmp_path / "run"
    with pytest.raises(sphsim.RunInterrupted):
        sphsim.Simulation(scene).run(out, stop=lambda: True)
    sphsim.Simulation.resume(out).run()
    for name in ("snapshot_0001.h5", "snapshot_0003.h5"):
        with h5py.File(out / name) as a, h5py.File(tmp_path / "full" / name) as b:
            for dataset in b["PartType0"]:
                assert np.array_equal(a["PartType0"][dataset][()], b["PartType0"][dataset][()]), dataset


@pytest.mark.parametrize("dim", [1, 2])
def test_self_gravity_outside_3d_is_one_line(dim, tmp_path):
    proc = cli("run", "configs/collapse.yaml", "--set", f"dim={dim}", "--set",
               "effects=[pressure, self_gravity]", "--set", f"output.dir={tmp_path}/out")
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert err.strip().count("\n") == 0 and "self_gravity is 3D only" in err, err
    assert not (tmp_path / "out").exists()


def test_self_gravity_in_a_periodic_box_is_refused():
    with pytest.raises(sphsim.ConfigError, match="open box"):
        derive(sphsim.load_scene("sedov", {"effects": ["pressure", "self_gravity", "energy"]}))


def test_the_star_scenes_refuse_other_dimensions_and_gases():
    with pytest.raises(sphsim.ConfigError, match="n = 1 polytrope"):
        derive(sphsim.load_scene("polytrope", {"eos.n": 1.5}))
    with pytest.raises(sphsim.ConfigError, match="add it to effects"):
        derive(sphsim.load_scene("polytrope", {"effects": ["pressure", "damping"]}))


def test_collide_with_self_gravity_conserves_momentum_and_energy(tmp_path):
    """`sphsim collide --gravity self` as a user runs it, with the direct sum: momentum to round-off
    (the tree's is measured in the docs), the total energy through the impact."""
    proc = cli("collide", "--gravity", "self", "--n1", "300", "--n2", "200", "--t-end", "1.2", "--no-movie",
               "--no-plot", "--set", "collision.relax_time=1", "--set", "gravity.method=direct",
               "-o", tmp_path / "run")
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    rows = np.genfromtxt(tmp_path / "run" / "diagnostics.csv", delimiter=",", names=True)
    snap = sphsim.read_snapshot(sorted((tmp_path / "run").glob("snapshot_*.h5"))[-1])
    d = snap.data
    scale = (d["m"] * np.abs(d["v"]).sum(axis=0)).sum()
    assert np.abs((d["m"] * d["v"]).sum(axis=1)).max() < 1e-13 * scale
    assert rows["internal_energy"][-1] > 1.2 * rows["internal_energy"][0]   # the impact heated the gas
    total = rows["total_energy"]
    assert np.abs(total - total[0]).max() < 2e-3 * abs(total[0])
    assert snap.parameters["effects"] == ["pressure", "self_gravity", "viscosity", "energy", "variable_h"]


def test_bound_mass_leaves_out_what_escapes():
    """The remnant's bound mass (sphsim.verify.self_gravity): a cold ball keeps all but the
    particle shot out at ten times the escape speed, and one moving slowly away stays bound."""
    from types import SimpleNamespace

    from sphsim.verify.self_gravity import bound_mass

    rng = np.random.default_rng(0)
    n = 400
    d = rng.standard_normal((3, n))
    x = d / np.linalg.norm(d, axis=0) * rng.random(n) ** (1 / 3)
    v = np.zeros((3, n))
    x[:, 0], x[:, 1] = (3.0, 0.0, 0.0), (-3.0, 0.0, 0.0)
    v[0, 0], v[0, 1] = 10.0 * np.sqrt(2.0 / 3.0), -0.1 * np.sqrt(2.0 / 3.0)   # escape speed at r = 3: sqrt(2 G M / r)
    m = np.full(n, 1.0 / n)
    snap = SimpleNamespace(n=n, data={"x": x, "v": v, "m": m, "h": np.full(n, 0.1), "u": np.zeros(n),
                                      "ids": np.arange(1, n + 1)},
                           parameters={"kernel.kind": "cubic_spline", "gravity.G": 1.0, "gravity.opening_angle": 0.5})
    assert bound_mass(snap) == pytest.approx(1.0 - 1.0 / n, rel=1e-12)


def test_the_free_fall_limit_is_among_the_step_limits():
    """dt: auto takes the smallest of the effects' own limits: self_gravity's is
    time.force_factor / sqrt(G rho_max) of the evaluated state (a guard: in a smooth star the
    force criterion, sqrt(h/R) of it, binds first)."""
    scene, derived, S = start("polytrope", **{"particles.n": 300, "gravity.G": 2.0})
    forces = Forces(scene, derived)
    S = forces(S)
    assert forces.max_dt(0.25) == pytest.approx(0.25 / np.sqrt(2.0 * S.rho.max()), rel=1e-12)


def test_the_softening_correction_is_not_named_but_comes_with_variable_h():
    from sphsim.engine.scheme import term_effects

    with pytest.raises(sphsim.ConfigError, match="comes with self_gravity and variable_h"):
        sphsim.load_scene("polytrope", {"effects": ["pressure", "self_gravity", "self_gravity_softening"]})
    assert "self_gravity_softening" in term_effects(["pressure", "self_gravity", "variable_h"])
    assert "self_gravity_softening" not in term_effects(["pressure", "self_gravity"])


def test_a_polytrope_run_reports_its_lane_emden_error(tmp_path):
    """`sphsim run configs/polytrope.yaml` ends with one line against Lane-Emden, whose number is
    the L1 of the last snapshot's density against the exact profile."""
    proc = cli("run", "configs/polytrope.yaml", "--set", "particles.n=400", "--set", "time.t_end=0.2",
               "--set", "output.every=0.2", "-o", tmp_path / "run")
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    line = out.strip().splitlines()[-1]
    snap = sphsim.read_snapshot(tmp_path / "run" / "snapshot_0001.h5")
    r = np.sqrt(((snap.data["x"] - (snap.data["m"] * snap.data["x"]).sum(axis=1)[:, None]) ** 2).sum(axis=0))
    rho = exact.polytrope_density(r, 1.0, 1.0)
    inside = r < 0.8
    l1 = np.abs(snap.data["rho"][inside] - rho[inside]).sum() / rho[inside].sum()
    assert line == f"density profile vs Lane-Emden n = 1: relative L1 error {l1:.3%} (r < 0.8 R)"
