"""Sweeps: many independent runs of one scene over a grid of parameters, on Dask.

spec.py    the sweep file -> frozen dataclasses -> points (each a list of --set overrides)
runner.py  the Dask task, the local cluster or an existing scheduler, progress
table.py   DIR/results.csv, appended as runs finish (what makes a sweep resumable)
plot.py    --plot: a quantity against a varied parameter, or error against wall time
quantities.py  what a sweep records from a run folder (errors, periods, wall time)

May import: `sphsim.viz` and everything below it. Independent of `sphsim.verify`.
"""
from sphsim.sweep.runner import RESULTS, execute, run_sweep
from sphsim.sweep.spec import Point, Sweep, SweepError, load_sweep, parse_sweep, points

__all__ = ["RESULTS", "Point", "Sweep", "SweepError", "execute", "load_sweep", "parse_sweep", "points",
           "run_sweep"]
