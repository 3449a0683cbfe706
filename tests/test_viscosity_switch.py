"""The Cullen & Dehnen viscosity switch: its velocity gradients against an O(N^2) NumPy reference,
alpha rising at a shock and decaying behind it, a resumed run bitwise the uninterrupted one."""
import h5py
import numpy as np
import pytest

import sphsim
from sphsim.engine.forces import Forces
from sphsim.engine.particles import new_particles
from sphsim.scene.registry import derive

import naive


def gradient_reference(x, v, m, rho, h, kernel, dim, period):
    """div v_i = -(1/rho_i) sum_j m_j v_ij . grad_i W(r_ij, h_i), |curl v_i| likewise."""
    dx, r = naive.pair_geometry(x, dim, period)
    div, curl = np.empty(x.shape[1]), np.empty(x.shape[1])
    for i in range(x.shape[1]):
        _, F = naive.kernel_values(kernel, dim, r[i], h[i])
        dv = v[:dim, [i]] - v[:dim]
        div[i] = -(m * F * (dv * dx[:, i]).sum(axis=0)).sum() / rho[i]
        c = m * F * (dv[0] * dx[1, i] - dv[1] * dx[0, i])
        curl[i] = abs(c.sum()) / rho[i]
    return div, curl


@pytest.mark.parametrize("variable_h", [False, True])
def test_velocity_gradients_equal_the_pair_sum(variable_h):
    effects = ["pressure", "viscosity_switch", "energy"] + (["variable_h"] if variable_h else [])
    scene = sphsim.load_scene("gresho", {"particles.per_side": 16, "effects": effects, "kernel.gradient": "standard",
                                         "viscosity_switch.velocity": "pairwise"})
    derived = derive(scene)
    forces = Forces(scene, derived)
    rng = np.random.default_rng(2)
    x = np.zeros((3, 256))
    x[:2] = rng.uniform(0, 1, (2, 256))
    v = np.zeros_like(x)
    v[:2] = rng.normal(size=(2, 256))
    S = forces(new_particles(x, v, np.full(256, 1 / 256), derived.h, u=np.ones(256)))
    divv, curl = np.empty(256), np.empty(256)
    forces.module.velocity_gradients(S, *forces.smoothing.density(forces.module, S, (), None)[1][:forces._structure],
                                     forces._sigma, divv, curl)
    div_ref, curl_ref = gradient_reference(S.x, S.v, S.m, S.rho * S.omega, S.h, scene.kernel.kind, 2, derived.box.period)
    scale = np.abs(div_ref).max()
    np.testing.assert_allclose(divv, div_ref, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(curl, curl_ref, rtol=0, atol=1e-12 * np.abs(curl_ref).max())


def test_alpha_rises_at_the_shock_and_decays_behind_it(tmp_path):
    """Sod, every 0.01: the particles the shock crossed (it starts at x = 0 and runs at 1.75) got
    alpha > 0.3 as it passed, and have lost part of it by t = 0.2 (tau = h / (0.1 c) ~ 0.35);
    those it has not reached yet (x > 0.5) never switched on."""
    scene = sphsim.load_scene("sod", {"effects": ["pressure", "viscosity_switch", "energy"],
                                      "shock_tube.n_left": 200, "output.every": 0.01})
    summary = sphsim.Simulation(scene).run(tmp_path / "sod")
    alpha = []
    for path in summary["snapshots"]:
        with h5py.File(path) as f:
            alpha.append(f["PartType0/ViscosityAlpha"][()])
            if len(alpha) == 1:
                x0 = f["PartType0/SceneCoordinates"][:, 0]   # the scene's x (Coordinates: GADGET's box)
    alpha = np.array(alpha)
    crossed = (x0 > 0.0) & (x0 < 0.2)
    peak, final = alpha[:, crossed].max(axis=0), alpha[-1, crossed]
    assert crossed.sum() >= 4 and (peak > 0.3).all(), peak
    assert (final < 0.85 * peak).all(), (peak, final)
    assert alpha[:, (x0 > 0.5) & (x0 < 0.7)].max() < 0.01


def test_the_switch_keeps_a_vortex_cleaner_than_constant_alpha(tmp_path):
    """Gresho, 24^2, t = 0.3: the switch lets alpha decay in the shear, constant alpha = 1 does not."""
    errors = {}
    for effects in (["pressure", "viscosity", "energy"], ["pressure", "viscosity_switch", "energy"]):
        scene = sphsim.load_scene("gresho", {"particles.per_side": 24, "effects": effects, "time.t_end": 0.3,
                                             "output.every": 0.3})
        S = sphsim.Simulation(scene).run_to_end()
        from sphsim.analysis.gresho import gresho_l1
        errors[effects[1]] = gresho_l1(S.x[0], S.x[1], S.v[0], S.v[1], box=(1.0, 1.0))
    assert errors["viscosity_switch"] < 0.7 * errors["viscosity"], errors


def test_a_resumed_run_with_the_switch_is_bitwise_the_uninterrupted_one(tmp_path):
    scene = sphsim.load_scene("gresho", {"particles.per_side": 16, "time.t_end": 0.2, "output.every": 0.05,
                                         "effects": ["pressure", "viscosity_switch", "energy"]})
    sphsim.Simulation(scene).run(tmp_path / "full")
    out = tmp_path / "run"
    with pytest.raises(sphsim.RunInterrupted):
        sphsim.Simulation(scene).run(out, stop=lambda: True)
    sphsim.Simulation.resume(out).run()
    for name in ("snapshot_0002.h5", "snapshot_0004.h5"):
        with h5py.File(out / name) as a, h5py.File(tmp_path / "full" / name) as b:
            assert "ViscosityAlpha" in a["PartType0"]
            for dataset in b["PartType0"]:
                assert np.array_equal(a["PartType0"][dataset][()], b["PartType0"][dataset][()]), dataset


def test_naming_both_viscosities_is_one_clear_error():
    scene = sphsim.load_scene("gresho", {"effects": ["pressure", "viscosity", "viscosity_switch", "energy"]})
    with pytest.raises(sphsim.ConfigError, match="viscosity and viscosity_switch"):
        Forces(scene, derive(scene))


def test_the_balsara_limiter_cuts_alpha_in_shear_and_keeps_it_in_compression():
    """kind: balsara: alpha = alpha_max |div v| / (|div v| + |curl v| + 1e-4 c/h), from the same gradients."""
    from sphsim.engine.physics import viscosity_switch as switch

    prm = switch.params(sphsim.load_scene("gresho", {"effects": ["pressure", "viscosity_switch", "energy"],
                                                     "viscosity_switch.kind": "balsara"}), None)
    n = 3
    S = new_particles(np.zeros((3, n)), np.zeros((3, n)), np.ones(n), 0.1)
    S.cs[:] = 1.0
    divv, curl = np.array([-5.0, -0.01, 0.0]), np.array([0.0, 5.0, 0.0])
    alpha = switch.update(S, prm, divv, curl, 0.01, None).alpha
    np.testing.assert_allclose(alpha, [5.0 / (5.0 + 1e-3), 0.01 / (5.01 + 1e-3), 0.0])
