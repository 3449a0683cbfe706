"""Render-based figures and the diagnostics figure, through the library and the CLI."""
import numpy as np
import pytest
from click.testing import CliRunner

from sphsim.cli import main
from sphsim.engine.particles import new_particles
from sphsim.io import snapshot as io


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_plot_dir_draws_the_diagnostics_over_time(short_run, tmp_path):
    from sphsim.run.diagnostics import read_diagnostics
    from sphsim.viz.figures import diagnostics_figure

    _, summary = short_run
    folder = summary["snapshots"][0].parent
    result = invoke("plot", folder, "-o", tmp_path / "d.png")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "d.png").stat().st_size > 0
    d = read_diagnostics(folder)
    fig = diagnostics_figure(folder)
    energy, drift, momentum, step = fig.axes
    assert [line.get_label() for line in energy.lines] == ["kinetic", "internal", "potential", "total"]
    e = d["total_energy"]
    np.testing.assert_allclose(drift.lines[0].get_ydata(), (e - e[0]) / abs(e[0]), rtol=1e-12)
    np.testing.assert_array_equal(step.lines[0].get_ydata(), d["dt"][1:])
    assert [line.get_label() for line in momentum.lines] == ["p_x", "p_y", "p_z", "L_z"]


def test_plot_dir_without_diagnostics_is_one_line(tmp_path):
    result = invoke("plot", tmp_path)
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [f"Error: {tmp_path}: no diagnostics.csv (not a run folder)"]


def test_plot_render_shows_the_render_and_the_difference_from_the_exact_star(short_run, tmp_path):
    from sphsim.viz.figures import render_figure

    _, summary = short_run
    snap_path = summary["snapshots"][-1]
    result = invoke("plot", snap_path, "--render", "-o", tmp_path / "r.png")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "r.png").stat().st_size > 0
    fig = render_figure(io.read_snapshot(snap_path))
    axes = {ax.get_title(): ax for ax in fig.axes}
    assert "rendered density" in axes
    difference = axes["rendered - exact toy star density"]
    diff = difference.images[0].get_array()
    assert np.abs(diff).max() > 0 and abs(float(diff.mean())) < 0.1   # a real, small difference
    result = invoke("plot", snap_path, "--render", "speed", "-o", tmp_path / "s.png")
    assert result.exit_code == 0, result.output


def test_plot_render_of_an_unknown_quantity_is_one_line(short_run):
    _, summary = short_run
    result = invoke("plot", summary["snapshots"][-1], "--render", "colour")
    assert result.exit_code == 2
    assert len(result.output.strip().splitlines()) == 1 and "unknown quantity 'colour'" in result.output


def test_end_of_run_figure_renders_above_the_threshold(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from sphsim.viz.plotting import RENDER_ABOVE
    from sphsim.viz.plotting import _star_figure

    rng = np.random.default_rng(0)
    for n in (RENDER_ABOVE, RENDER_ABOVE + 1):
        x = np.zeros((3, n))
        x[:2] = rng.standard_normal((2, n)) * 0.3
        S = new_particles(x, np.zeros((3, n)), np.full(n, 1.0 / n), 0.03)
        S.rho[:] = 1.0
        io.write_snapshot(tmp_path / "s.h5", S, 0.0, 0, 2, {"kernel.kind": "cubic_spline"})
        left = _star_figure(io.read_snapshot(tmp_path / "s.h5")).axes[0]
        assert (len(left.images) == 1) == (n > RENDER_ABOVE)
        assert (len(left.collections) == 1) == (n <= RENDER_ABOVE)
    scattered = _star_figure(io.read_snapshot(tmp_path / "s.h5"), scatter=True).axes[0]
    assert len(scattered.collections) == 1 and not scattered.images     # the scatter stays available
    result = invoke("plot", tmp_path / "s.h5", "--scatter", "-o", tmp_path / "scatter.png")
    assert result.exit_code == 0, result.output


def test_movie_render_has_one_extent_and_a_progress_bar(short_run, tmp_path):
    from PIL import Image

    from sphsim.viz.render_movie import rendered_frames

    _, summary = short_run
    folder = summary["snapshots"][0].parent
    result = invoke("movie", folder, "--render", "-o", tmp_path / "m.gif")
    assert result.exit_code == 0, result.output
    assert "rendering, encoding" in result.output
    assert Image.open(tmp_path / "m.gif").n_frames == len(summary["snapshots"])
    snaps, images, extent = rendered_frames(summary["snapshots"])
    for snap in snaps:      # every particle of every frame inside the one extent
        x = snap.data["x"]
        assert extent[0] < x[0].min() and x[0].max() < extent[1]
        assert extent[2] < x[1].min() and x[1].max() < extent[3]
    cell = (extent[1] - extent[0]) * (extent[3] - extent[2]) / images[0].size
    for image in images:    # the frames keep the star's mass: nothing falls off the common grid
        assert image.sum() * cell == pytest.approx(2.0, rel=1e-3)
