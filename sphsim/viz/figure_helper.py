"""The end-of-run figure drawn by a helper process that starts with the run.

Importing matplotlib (and the figure modules) is about a third of a small cached run: 0.65 s
of 1.7 s for configs/collapse.yaml, which steps on one core (below threads.SERIAL_BELOW
particles). A helper process started with the run does those imports on the idle core, then
draws the final snapshot when asked: cached runs took 1.25-1.33 s instead of 1.42-1.70 s
(measured interleaved, 2 cores).

The figure is plotting.draw_snapshot's either way, bytes included: the helper runs it. Where the
helper could not start, died or failed, this process draws the figure itself, so every error
is the one drawing here gives. The helper starts only while a core is idle, and not in a cold
first run: its compile servers have every core (measured: no gain there).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

DRAW_SECONDS = 300   # a helper that has not drawn by then is killed, and the figure drawn here


class FigureHelper:
    """One helper process for one figure, beside a run on `threads` threads (none where the run
    draws no figure); a context manager that ends the helper however the run ends."""

    def __init__(self, threads=1, wanted=True):
        self.threads, self.wanted, self.proc = threads, wanted, None

    def start(self):
        """Start the helper (once, and only while a core is idle); harmless to call again."""
        if self.wanted and self.proc is None and _core_idle(self.threads):
            # The run's thread count, so that a rendered figure runs the twins this process would
            # (sphsim.engine.jit.Twins), compiled or cached alike.
            from sphsim.engine.child import command

            argv, env = command("sphsim.viz.figure_helper", dict(os.environ, NUMBA_NUM_THREADS=str(self.threads)))
            try:
                self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                             stderr=subprocess.DEVNULL, env=env,
                                             start_new_session=True)   # a Ctrl-C is the run's

            except OSError:
                self.proc = False   # no process to be had: the figure is drawn here

    def draw(self, snapshot, snapshot_path, figure_path):
        """Save the figure of `snapshot` (read from snapshot_path) to figure_path; returns it."""
        if self._drawn_by_helper(snapshot_path, figure_path):
            return Path(figure_path)
        from sphsim.viz.plotting import draw_snapshot

        return draw_snapshot(snapshot, figure_path)

    def _drawn_by_helper(self, snapshot_path, figure_path):
        if not self.proc:
            return False
        request = json.dumps({"snapshot": str(snapshot_path), "figure": str(figure_path)}) + "\n"
        try:
            reply, _ = self.proc.communicate(request.encode(), timeout=DRAW_SECONDS)
        except (OSError, subprocess.TimeoutExpired):
            self.close()
            return False
        return reply == b"drawn\n"

    def close(self):
        if self.proc and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _core_idle(threads):
    """Whether a core is free beside the run's threads, by the tasks runnable right now (Linux's
    /proc/loadavg): the 1-minute load average still counts the run before this one, so it
    would refuse the helper to back-to-back runs on an idle machine. Elsewhere that average."""
    try:
        with open("/proc/loadavg") as f:
            others = int(f.read().split()[3].partition("/")[0]) - 1   # less this process
    except (OSError, ValueError, IndexError):
        try:
            others = os.getloadavg()[0]
        except (OSError, AttributeError):   # no load average (Windows): no helper
            return False
    return others + threads < (os.cpu_count() or 1)


def serve():
    """The helper: import what drawing needs, then draw the one figure asked for on stdin."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.backends.backend_agg  # noqa: F401 (what savefig loads: here, while the run steps)
    from sphsim.io.snapshot import read_snapshot
    from sphsim.viz import _figure
    from sphsim.viz.plotting import draw_snapshot

    _figure.subplots()   # defines the Figure class: matplotlib.figure and its axes load now
    line = sys.stdin.readline()
    if not line:
        return   # the run ended without a figure
    request = json.loads(line)
    try:
        draw_snapshot(read_snapshot(request["snapshot"]), request["figure"])
    except Exception:   # the run draws it again itself and reports what went wrong
        return
    sys.stdout.write("drawn\n")


if __name__ == "__main__":
    serve()
    sys.stdout.flush()
    os._exit(0)   # the figure is written and closed; the run waits for this process to end
