"""The sphsim command line. Thin: parse, call the library, report.

Bad input exits with status 2 and one line naming what is wrong; a run that fails numerically
exits with status 1 and keeps every snapshot it wrote.
"""
import sys
import time
from pathlib import Path

import click

from sphsim.config import ConfigError, load_scene

SNAPSHOT_GLOB = "snapshot_*.h5"


class InputError(click.ClickException):
    """Bad input: printed as one 'Error: ...' line, exit status 2."""

    exit_code = 2


class RunFailed(click.ClickException):
    exit_code = 1


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sphsim")
def main():
    """sphsim: Smoothed Particle Hydrodynamics toy stars on the command line."""


@main.command()
@click.argument("config", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Override a config key by its dotted path, value parsed as YAML (repeatable).")
@click.option("--output", "-o", type=click.Path(file_okay=False), help="Output folder (output.dir).")
@click.option("--threads", type=click.IntRange(min=1), help="Numba threads (default: all cores).")
@click.option("--overwrite", is_flag=True, help="Replace a run already in the output folder.")
@click.option("--no-plot", is_flag=True, help="Skip the end-of-run figure.")
def run(config, overrides, output, threads, overwrite, no_plot):
    """Run the scene in CONFIG: snapshots, diagnostics.csv and a figure in the output folder."""
    from sphsim.simulation import SimulationError

    sim = _prepare(config, overrides, output, threads)
    out = Path(sim.scene.output.dir)
    _check_output_dir(out, overwrite)
    try:
        summary = _run_with_progress(sim, out)
    except SimulationError as err:
        raise RunFailed(f"{err}; snapshots up to t = {sim.last_snapshot_time:.6g} kept in {out}") from None
    _report(sim, out, summary, no_plot)


def _prepare(config, overrides, output, threads):
    """Everything that can refuse the input, before anything is written."""
    from sphsim.neighbours.cell_list import CellListError
    from sphsim.simulation import Simulation

    if output is not None:
        overrides = tuple(overrides) + (f"output.dir={output}",)
    try:
        scene = load_scene(config, overrides)
    except ConfigError as err:
        raise InputError(str(err)) from None
    if threads is not None:
        import numba

        if threads > numba.config.NUMBA_NUM_THREADS:
            raise InputError(f"--threads: at most {numba.config.NUMBA_NUM_THREADS} on this machine")
        numba.set_num_threads(threads)
    try:
        return Simulation(scene)
    except CellListError as err:
        raise InputError(f"initial state: {err}") from None


def _check_output_dir(out, overwrite):
    if out.exists() and not out.is_dir():
        raise InputError(f"output.dir: {out} exists and is not a folder")
    old = sorted(out.glob(SNAPSHOT_GLOB)) if out.is_dir() else []
    if old and not overwrite:
        raise InputError(f"output.dir: {out} already holds a run ({len(old)} snapshots); "
                         "pass --overwrite to replace it or choose another --output")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".sphsim-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise InputError(f"output.dir: cannot write to {out} ({err.strerror})") from None
    for path in old + [out / "diagnostics.csv", out / "final.png"]:
        path.unlink(missing_ok=True)


def _run_with_progress(sim, out):
    """Run with a progress bar on a terminal: simulated time and steps/s."""
    warn = lambda message: click.echo(f"\nWarning: {message}", err=True)
    if not sys.stderr.isatty():
        return sim.run(out, warn=warn)
    started, t_end, shown = time.perf_counter(), sim.scene.time.t_end, [0]

    def show(s):
        if s is None:
            return ""
        rate = s.step / max(time.perf_counter() - started, 1e-9)
        return f"t = {s.time:8.3f} / {t_end:g}   {rate:7.0f} steps/s"

    def on_step(s):
        done = int(1000 * s.time / t_end)
        bar.update(done - shown[0], s)
        shown[0] = done

    with click.progressbar(length=1000, label="running", item_show_func=show, show_eta=True,
                           file=sys.stderr) as bar:
        return sim.run(out, on_step=on_step, warn=warn)


def _report(sim, out, summary, no_plot):
    from sphsim import io

    snaps = summary["snapshots"]
    click.echo(f"{summary['steps']} steps in {summary['wall']:.2f} s "
               f"({summary['steps'] / max(summary['wall'], 1e-9):.0f} steps/s), "
               f"N = {sim.state.m.size}, {sim.scene.dim}D")
    click.echo(f"snapshots:   {len(snaps)} files, {snaps[0]} ... {snaps[-1].name}")
    click.echo(f"diagnostics: {summary['diagnostics']}")
    if not no_plot:
        from sphsim.plotting import draw_snapshot, profile_error

        final = io.read_snapshot(snaps[-1])
        figure = draw_snapshot(final, out / "final.png")
        click.echo(f"figure:      {figure}")
        error = profile_error(final)
        if error is not None:
            click.echo(f"density profile vs exact toy star: relative L1 error {error:.3%} (r < 0.8 R)")


def _read(snapshot):
    from sphsim.io import SnapshotError, read_snapshot

    try:
        return read_snapshot(snapshot)
    except SnapshotError as err:
        raise InputError(str(err)) from None


@main.command()
@click.argument("snapshot", type=click.Path(dir_okay=False))
@click.option("--output", "-o", type=click.Path(dir_okay=False), help="PNG path (default: beside the snapshot).")
def plot(snapshot, output):
    """Draw the particles/profile figure of SNAPSHOT.h5."""
    from sphsim.plotting import draw_snapshot

    snap = _read(snapshot)
    path = Path(output) if output else Path(snapshot).with_suffix(".png")
    click.echo(f"figure: {draw_snapshot(snap, path)}")


@main.command()
@click.argument("snapshot", type=click.Path(dir_okay=False))
def info(snapshot):
    """Print time, particle count, dimension and the stored parameters of SNAPSHOT.h5."""
    snap = _read(snapshot)
    click.echo(f"file:       {snapshot}")
    click.echo(f"time:       {snap.time:.10g}")
    click.echo(f"step:       {snap.step}")
    click.echo(f"particles:  {snap.n}")
    click.echo(f"dimension:  {snap.dim}")
    click.echo("parameters:")
    for key in sorted(snap.parameters):
        click.echo(f"  {key} = {snap.parameters[key]}")


if __name__ == "__main__":
    main()
