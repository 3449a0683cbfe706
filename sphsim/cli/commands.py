"""The sphsim command line. Thin: parse, call the library, report.

Bad input exits with status 2 and one line naming what is wrong; a run that fails numerically
exits with status 1 and keeps every snapshot it wrote.
"""
import atexit
import os
import sys
import threading
from pathlib import Path

import click

from sphsim.cli.common import (InputError, Interrupted, NumberArg, OneLineGroup, PathArg, RunFailed, _agg,
                               _check_target, _read, write_movie)
from sphsim.cli.run_scene import _run_scene


@click.group(cls=OneLineGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sphsim")
def main():
    """sphsim: Smoothed Particle Hydrodynamics toy stars on the command line."""


def run_options(fn):
    """The options `run` and `collide` share."""
    for decorator in reversed([
        click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
                     help="Override a config key by its dotted path, value parsed as YAML (repeatable)."),
        click.option("--output", "-o", type=PathArg("folder"), help="Output folder (output.dir)."),
        click.option("--threads", type=NumberArg(integer=True, minimum=1),
                     help="Numba threads (default: all cores, one below 2000 particles)."),
        click.option("--overwrite", is_flag=True, help="Replace a run already in the output folder."),
        click.option("--no-plot", is_flag=True, help="Skip the end-of-run figure."),
        click.option("--resume", "resume_dir", type=PathArg("folder"),
                     help="Continue the run in this folder from its last complete snapshot."),
    ]):
        fn = decorator(fn)
    return fn


@main.command()
@click.argument("config", type=PathArg("file"))
@run_options
@click.option("--movie", is_flag=True, help="Also turn the snapshots into a movie.")
def run(config, overrides, output, threads, overwrite, no_plot, resume_dir, movie):
    """Run the scene in CONFIG: snapshots, diagnostics.csv and a figure in the output folder.

    CONFIG is a scene file, or the name of a scene shipped with sphsim (collapse, collide, sod,
    ... as in configs/), with or without .yaml."""
    _run_scene(config, overrides, output, threads, overwrite, no_plot, movie, resume_dir)


@main.command()
@click.option("--n1", type=NumberArg(integer=True), help="Particles in star 1 (star1.n).")
@click.option("--n2", type=NumberArg(integer=True), help="Particles in star 2 (star2.n).")
@click.option("--m1", type=NumberArg(), help="Mass of star 1 (star1.mass).")
@click.option("--m2", type=NumberArg(), help="Mass of star 2 (star2.mass).")
@click.option("--r1", type=NumberArg(), help="Radius of star 1 (star1.radius).")
@click.option("--r2", type=NumberArg(), help="Radius of star 2 (star2.radius).")
@click.option("--separation", type=NumberArg(), help="Distance between the centres at t = 0.")
@click.option("--speed", type=NumberArg(), help="Relative approach speed at t = 0.")
@click.option("--impact-parameter", type=NumberArg(), help="Offset across the line of approach.")
@click.option("--t-end", type=NumberArg(), help="End time (time.t_end).")
@click.option("--from", "relaxed_from", type=PathArg("folder"),
              help="A previous collide run folder: reuse its relaxed stars instead of relaxing again.")
@click.option("--gravity", type=click.Choice(["toy", "self"]), default="toy", show_default=True,
              help="toy: the lecture's toy stars (configs/collide.yaml); self: n = 1 polytropes under "
                   "their own gravity, 3D (configs/collide_self_gravity.yaml).")
@run_options
@click.option("--no-movie", is_flag=True, help="Skip the movie.")
def collide(n1, n2, m1, m2, r1, r2, separation, speed, impact_parameter, t_end, relaxed_from, gravity,
            overrides, output, threads, overwrite, no_plot, resume_dir, no_movie):
    """Two stars collide: toy stars, or with --gravity self polytropes under their own gravity.

    The toy stars are the lecture's Simulation 2 (defaults in configs/collide.yaml); --gravity self
    takes configs/collide_self_gravity.yaml (3D)."""
    shortcuts = {"star1.n": n1, "star2.n": n2, "star1.mass": m1, "star2.mass": m2,
                 "star1.radius": r1, "star2.radius": r2, "collision.separation": separation,
                 "collision.speed": speed, "collision.impact_parameter": impact_parameter,
                 "time.t_end": t_end}
    sets = [(key, value) for key, value in shortcuts.items() if value is not None]   # read already
    if relaxed_from is not None:
        from sphsim.run.output import RELAXED_FILES

        folder = Path(relaxed_from)
        for n, name in enumerate(RELAXED_FILES, start=1):
            if not (folder / name).is_file():
                raise InputError(f"--from: {folder} has no {name} (give the folder of a collide run)")
            sets.append((f"star{n}.relaxed", str(folder / name)))   # a path: literal, not YAML
    config = "collide_self_gravity.yaml" if gravity == "self" else "collide.yaml"
    _run_scene(bundled_config(config), sets + list(overrides), output, threads, overwrite,
               no_plot, not no_movie, resume_dir)


class _CaseOption(click.Option):
    """--case, whose help lists the case names (read from sphsim.verify.cases only when help is shown)."""

    def get_help_record(self, ctx):
        from sphsim.verify.cases import cases

        self.help = f"Run only this case (repeatable): {', '.join(name for name, _ in cases(True))}."
        return super().get_help_record(ctx)


@main.command()
@click.option("--quick", is_flag=True, help="CI-sized runs (tens of seconds in all).")
@click.option("--output", "-o", type=PathArg("folder"), default="output/verify", show_default=True)
@click.option("--case", "only", multiple=True, cls=_CaseOption, help="Run only this case (repeatable).")
@click.option("--variable-h", is_flag=True, help="Every case with variable smoothing lengths (effect variable_h).")
def verify(quick, output, only, variable_h):
    """Run every verification case against its exact solution: one table, a figure per case."""
    from sphsim.scene.bounds import short
    from sphsim.verify.cases import cases, format_table, run_all, write_table

    _agg()

    known = [name for name, _ in cases(quick)]
    for name in only:
        if name not in known:
            raise InputError(f"--case: unknown case {short(name)} (known: {', '.join(known)})")
    _check_target(output, folder=True)
    rows = run_all(output, quick=quick, only=set(only) or None, knobs={"variable_h": variable_h},
                   on_case=_case_progress)
    click.echo(format_table(rows))
    table = write_table(rows, Path(output) / "verify.csv")
    click.echo(f"\ntable: {table}\nfigures: {Path(output)}/*.png")


def _case_progress(k, total, name, seconds):
    """verify's progress on stderr: `[k/total] name ... 4.1 s`, a line per case."""
    if seconds is None:
        click.echo(f"[{k}/{total}] {name} ...", nl=False, err=True)
    else:
        click.echo(f" {seconds:.1f} s", err=True)


@main.command()
@click.argument("sweep_file", required=False, metavar="SWEEP.yaml", type=PathArg("file"))
@click.option("--scheduler", metavar="ADDRESS", help="Submit to this Dask scheduler (tcp://host:port) "
              "instead of starting a local cluster.")
@click.option("--workers", type=NumberArg(integer=True, minimum=1), help="Local cluster size (default: one per core).")
@click.option("--output", "-o", type=PathArg("folder"),
              help="Sweep folder (default: output/sweeps/NAME): results.csv and runs/.")
@click.option("--threads", type=NumberArg(integer=True, minimum=1), default=1, show_default=True,
              help="Numba threads per run (the local cluster gets cores / threads workers).")
@click.option("--retry-failed", is_flag=True, help="Run the points recorded as failed again.")
@click.option("--plot", "plot_dir", type=PathArg("folder"), metavar="DIR",
              help="Draw the results in DIR (a sweep folder) instead of running.")
def sweep(sweep_file, scheduler, workers, output, threads, retry_failed, plot_dir):
    """Run the grid of runs in SWEEP.yaml on Dask, one row per run in DIR/results.csv.

    Runs already in results.csv are skipped, so the same command finishes an interrupted sweep."""
    from sphsim.sweep import SweepError, load_sweep, run_sweep

    if (sweep_file is None) == (plot_dir is None):
        raise InputError("give a sweep file to run, or --plot DIR to draw a sweep's results")
    if workers is not None and scheduler is not None:
        raise InputError("--workers sizes the local cluster; an existing --scheduler has its own")
    try:
        if plot_dir is not None:
            from sphsim.sweep.plot import plot_sweep

            _agg()

            for path in plot_sweep(plot_dir):
                click.echo(f"figure: {path}")
            return
        spec = load_sweep(sweep_file)
        out = output or f"output/sweeps/{Path(sweep_file).stem}"
        try:
            run_sweep(spec, out, scheduler, workers, retry_failed, echo=click.echo, threads=threads)
        except KeyboardInterrupt:
            raise Interrupted(f"interrupted; the finished runs are in {out}/results.csv: run the same "
                              "command again to finish the rest") from None
    except SweepError as err:
        raise InputError(str(err)) from None


@main.command()
@click.argument("directory", type=PathArg("folder"))
@click.option("--output", "-o", type=PathArg("file"), help="Movie path (default: DIR/movie.mp4; .gif for a GIF).")
@click.option("--fps", type=NumberArg(integer=True, minimum=1), default=12, show_default=True)
@click.option("--render", "rendered", is_flag=True,
              help="Frames of the rendered density (one colour scale for all) instead of particles.")
def movie(directory, output, fps, rendered):
    """Turn the snapshots in DIRECTORY into an MP4 movie (a GIF when -o names a .gif)."""
    if output is not None:
        _check_target(output)
    click.echo(f"movie:       {write_movie(Path(directory), output, fps, rendered)}")


def bundled_config(name):
    """Path of a scene file shipped with the package (sphsim/configs, also ./configs in the repo)."""
    from importlib import resources

    return str(resources.files("sphsim") / "configs" / name)


@main.command()
@click.argument("snapshot", type=PathArg("entry"))
@click.option("--output", "-o", type=PathArg("file"),
              help="Figure path, .png (default: beside the snapshot; DIR/diagnostics.png for a run "
                   "folder), .jpg, .pdf or .svg.")
@click.option("--render", "quantity", is_flag=False, flag_value="density", default=None, metavar="[QUANTITY]",
              help="Render QUANTITY (default density) by kernel interpolation; toy stars also "
                   "get the map of rendered minus exact density.")
@click.option("--scatter", is_flag=True, help="Particle scatter at any N (rendered above N = 2000 otherwise).")
def plot(snapshot, output, quantity, scatter):
    """Draw the particles/profile figure of SNAPSHOT.h5, or with a run folder the diagnostics over time."""
    if Path(snapshot).is_dir():
        return _plot_diagnostics(Path(snapshot), output)
    from sphsim.viz.plotting import FIGURE_FORMATS, draw_snapshot

    _agg()
    path = Path(output) if output else Path(snapshot).with_suffix(".png")
    if path.suffix.lower() not in FIGURE_FORMATS:
        raise InputError(f"--output: {path}: unknown figure format {path.suffix!r} "
                         f"(use {', '.join(FIGURE_FORMATS)})")
    snap = _read(snapshot)
    _check_target(path)
    from sphsim.viz._figure import save
    from sphsim.viz.figures import render_figure
    from sphsim.viz.rendering import RenderError

    try:
        if quantity is None:
            click.echo(f"figure: {draw_snapshot(snap, path, scatter)}")
        else:
            click.echo(f"figure: {save(render_figure(snap, quantity), path)}")
    except RenderError as err:
        raise InputError(f"{snapshot}: {err}") from None
    except OSError as err:
        from sphsim.run.faults import describe_os_error

        raise RunFailed(describe_os_error(err, path)) from None


def _plot_diagnostics(directory, output):
    from sphsim.errors import SphsimError
    from sphsim.scene.bounds import cut_path
    from sphsim.viz._figure import save
    from sphsim.viz.figures import diagnostics_figure

    if not (directory / "diagnostics.csv").is_file():
        raise InputError(f"{cut_path(directory)}: no diagnostics.csv (not a run folder)")
    try:
        fig = diagnostics_figure(directory)
    except (SphsimError, ValueError, KeyError) as err:
        raise InputError(f"{directory}/diagnostics.csv: not readable ({err})") from None
    click.echo(f"figure: {save(fig, Path(output) if output else directory / 'diagnostics.png')}")


@main.command()
@click.argument("snapshot", type=PathArg("file"))
def info(snapshot):
    """Print time, particle count, dimension and the stored parameters of SNAPSHOT.h5."""
    from sphsim.io.checked import integrity_line

    snap = _read(snapshot)   # the checked reader: no link followed, every value against its digest
    click.echo(f"file:       {snapshot}")
    click.echo(f"integrity:  {integrity_line(snapshot, snap)}")
    click.echo(f"time:       {snap.time:.10g}")
    click.echo(f"step:       {snap.step}")
    click.echo(f"particles:  {snap.n}")
    click.echo(f"dimension:  {snap.dim}")
    shown, unused = _used_parameters(snap.parameters)
    click.echo("parameters:")
    for key in shown:
        click.echo(f"  {key} = {snap.parameters[key]}")
    if unused:
        click.echo(f"  (not shown: {', '.join(unused)}: effects this scene does not use)")


def _used_parameters(parameters):
    """(keys to show, sorted; sections of effects the stored `effects` list does not name)."""
    from sphsim.engine.physics import EFFECTS, section_of

    effects = parameters.get("effects")
    if not isinstance(effects, list):   # a file from another code: show everything
        return sorted(parameters), []
    sections = {section_of(name) for name in EFFECTS}
    unused = ({key.split(".", 1)[0] for key in parameters if key.split(".", 1)[0] in sections}
              - {section_of(name) for name in effects})
    return sorted(k for k in parameters if k.split(".", 1)[0] not in unused), sorted(unused)


@main.command()
@click.argument("snapshot", type=click.Path(dir_okay=False))
@click.option("--format", "fmt", type=click.Choice(["swift"]), default="swift", show_default=True,
              help="swift: SWIFT's layout, for swiftsimio.")
@click.option("--output", "-o", type=click.Path(dir_okay=False),
              help="File to write (default: SNAPSHOT with the suffix .swift.hdf5).")
def export(snapshot, fmt, output):
    """Write SNAPSHOT.h5 in another code's layout (swiftsimio opens `--format swift`)."""
    from sphsim.io.interop import ExportError, write_swift

    snap = _read(snapshot)
    target = Path(output) if output else Path(snapshot).with_suffix(".swift.hdf5")
    try:
        write_swift(snap, target)
    except ExportError as err:
        raise InputError(f"{target}: cannot write: {err.strerror}") from None
    click.echo(f"{fmt}: {target}")


def entry():
    """The `sphsim` command: main, then a prompt exit. An interpreter that has loaded numba takes
    0.15-0.25 s to tear itself down (measured: a sixth of a cached collapse run), after every
    file is closed and every exit handler has run; so once they have, the process just ends.
    Where another Python thread still runs, it ends the usual way (which waits for it)."""
    try:
        main()
    except SystemExit as stop:
        code = stop.code
    else:
        code = 0
    if not isinstance(code, (int, type(None))) or any(t.is_alive() and not t.daemon for t in
                                                     threading.enumerate() if t is not threading.main_thread()):
        sys.exit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):   # a reader that went away (| head): nothing to tell it
            pass
    os._exit(code or 0)
