"""The benchmark scripts' own analysis and figures, from the study's shipped table (docs/): the
part of a benchmark that runs after minutes of runs must not be the part that fails."""
import csv
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def accuracy_cost(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    import accuracy_cost

    yield accuracy_cost
    sys.modules.pop("accuracy_cost", None)


def shipped_rows():
    numeric = {"n": int, "neighbours": float, "cfl": float, "error": float, "wall_s": float}
    with open(ROOT / "docs" / "accuracy_cost.csv") as f:
        return [{k: numeric.get(k, str)(v) for k, v in row.items()} for row in csv.DictReader(f)]


def test_accuracy_cost_reports_and_draws_the_shipped_study(accuracy_cost, tmp_path, capsys):
    """Its table, cheapest settings and convergence rates, and its three-panel figure, from the
    rows in docs/accuracy_cost.csv (what the docs' tables quote)."""
    rows = shipped_rows()
    assert {r["case"] for r in rows} == set(accuracy_cost.CASES)
    accuracy_cost.report(rows)
    printed = capsys.readouterr().out
    sod = accuracy_cost.cheapest([r for r in rows if r["case"] == "sod"], 0.001)
    assert f"error {sod['error']:.3%} in {sod['wall_s']:.2f} s" in printed
    assert "static_2d  wendland_c4         auto    fixed h     p = 0.93" in printed
    path = tmp_path / "accuracy_cost.png"
    accuracy_cost.draw(tmp_path, path, rows)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 50_000


def test_the_readme_quotes_the_hard_cases_table():
    """The README's hard-cases row is what benchmarks/hard_cases.py wrote into docs/hard_cases.csv."""
    with open(ROOT / "docs" / "hard_cases.csv") as f:
        rows = {(r["case"], int(r["per_side"]), r["quantity"]): r for r in csv.DictReader(f)}
    readme = (ROOT / "README.md").read_text()
    sedov = rows[("sedov_2d", 128, "shock radius")]
    noh = rows[("noh", 128, "post-shock density")]
    small, large, largest = (rows[("gresho", n, "L1 v_phi")] for n in (32, 64, 128))
    assert (f"2D Sedov shock radius within {float(sedov['error']):.2%} at 128^2 ({float(sedov['wall_s']):.1f} s)"
            in readme)
    assert f"2D Noh post-shock density {float(noh['sph']):.2f} of 16 at 128^2 ({float(noh['wall_s']):.1f} s)" in readme
    assert f"Gresho L1(v_phi) {float(small['sph']):.4f} at 32^2 in {float(small['wall_s']):.1f} s" in readme
    assert f"{float(large['sph']):.4f} at 64^2 in {float(large['wall_s']):.1f} s" in readme
    assert f"{float(largest['sph']):.4f} at 128^2" in readme


def test_hard_cases_reports_the_shipped_table_beside_pysph(monkeypatch, capsys):
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    import hard_cases

    with open(ROOT / "docs" / "hard_cases.csv") as f:
        rows = [dict(r, per_side=int(r["per_side"]), sph=float(r["sph"]), exact=float(r["exact"]),
                     error=float(r["error"]), wall_s=float(r["wall_s"])) for r in csv.DictReader(f)]
    hard_cases.report(rows)
    printed = capsys.readouterr().out
    assert "CRKSPH, quintic   sphsim: " in printed and len(printed.splitlines()) > len(rows) + len(hard_cases.PYSPH)
    sys.modules.pop("hard_cases", None)


def test_gravity_benchmarks_reference_is_the_direct_sum(monkeypatch, tmp_path):
    """benchmarks/gravity.py's NumPy direct sum (its measure of the tree's error) against the
    engine's, on the polytrope's start; and its figure from the shipped docs/gravity_cost.csv."""
    import numpy as np

    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    import gravity

    from sphsim.engine.gravity import Field

    scene, _, S, _ = gravity.star(500)
    sample = np.arange(0, 500, 7)
    field = Field(scene.kernel.kind, 1.0, 0.5, "direct")
    exact = field(S.x, S.m, S.h, S.ids).acc[:, sample]
    np.testing.assert_allclose(gravity.reference(S, sample, field.soft), exact, rtol=1e-9, atol=1e-12)
    assert gravity.errors(exact * (1 + 1e-3), exact) == pytest.approx((1e-3, 1e-3))
    with open(ROOT / "docs" / "gravity_cost.csv") as f:
        rows = [{k: (v if k == "multipole" else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]
    path = tmp_path / "gravity_cost.png"
    gravity.figure(rows, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    sys.modules.pop("gravity", None)
