"""The lecture's verification cases (sphsim verify --case ...): their rows and figures."""
from click.testing import CliRunner

from sphsim.cli import main
from sphsim.verify.lecture import energy_forms


def test_energy_forms_case_rows_and_figure(tmp_path):
    """Quick size (N_left = 200). Measured max |E - E0| / E0: u-form 7.1e-6 (dt = 0.002) and
    1.9e-6 (0.001, 3.8x); e-form 3e-16 and 5e-16; L1 density 2.96% for both."""
    rows = {r["case"] + " " + r["quantity"]: r["sph"] for r in energy_forms(True, tmp_path)}
    u1, u2 = (rows[f"Sod N_left=200, u-form, dt={dt} max |E - E0| / E0"] for dt in ("0.002", "0.001"))
    e1, e2 = (rows[f"Sod N_left=200, e-form, dt={dt} max |E - E0| / E0"] for dt in ("0.002", "0.001"))
    assert 3.3 < u1 / u2 < 4.5 and max(e1, e2) < 1e-14
    density = [v for k, v in rows.items() if "L1 density" in k]
    assert len(density) == 2 and abs(density[0] - density[1]) < 0.05 * density[0]
    assert (tmp_path / "energy_forms.png").is_file()


def test_verify_knows_the_lecture_cases():
    result = CliRunner().invoke(main, ["verify", "--case", "nope"])
    assert result.exit_code == 2
    assert all(name in result.output for name in ("approximation", "collision_1977", "energy_forms"))


def test_approximation_case_rows_and_figures(tmp_path):
    """Quick size. Measured: order 1.98 (cubic) and 1.98 (Gaussian); at 20% disorder on 32^2
    the difference forms 0.05-0.09 against 0.8-2.9 for the other three."""
    from sphsim.verify.lecture import approximation

    rows = approximation(True, tmp_path)
    orders = [r["sph"] for r in rows if r["quantity"] == "order of <A> error in h"]
    assert len(orders) == 2 and all(1.9 < p < 2.1 for p in orders)
    for kernel in ("cubic_spline", "gaussian"):
        err = {r["quantity"]: r["sph"] for r in rows if r["case"] == f"grad x, 20% disorder, {kernel}"}
        assert max(err["symmetric_1"], err["symmetric_2"]) < 0.1 * min(err["direct"], err["symmetric_3"])
    assert (tmp_path / "approximation_h.png").is_file() and (tmp_path / "approximation_disorder.png").is_file()
