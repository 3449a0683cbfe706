"""Simulation: a scene's particles and forces, the run loop, snapshots and diagnostics."""
import csv
import math
import time as clock
from pathlib import Path

import numpy as np

from sphsim import io
from sphsim.config import AUTO, flatten, foreign_sections
from sphsim.forces import Forces
from sphsim.integrators import courant_dt, force_dt, leapfrog_step
from sphsim.scenes import scene_module

DIAGNOSTICS = ["step", "time", "dt", "kinetic_energy", "internal_energy", "potential_energy",
               "total_energy", "momentum_x", "momentum_y", "momentum_z", "angular_momentum_z",
               "max_speed", "min_density", "max_density"]

# Warn past 5x the Courant step: measured on damped collapses, 4.4x still converged, 9x did not.
COURANT_WARN_FACTOR = 5.0


class SimulationError(RuntimeError):
    """A run that cannot go on (a non-finite value); the message says where and when."""


def diagnostics(S, forces):
    """Conserved quantities and extremes of the state, by the names in DIAGNOSTICS."""
    speed2 = np.sum(S.v * S.v, axis=0)
    kinetic = 0.5 * float(np.sum(S.m * speed2))
    internal = float(np.sum(S.m * S.u))
    potential = forces.potential_energy(S)
    momentum = (S.m * S.v).sum(axis=1)
    return dict(kinetic_energy=kinetic, internal_energy=internal, potential_energy=potential,
                total_energy=kinetic + internal + potential,
                momentum_x=momentum[0], momentum_y=momentum[1], momentum_z=momentum[2],
                angular_momentum_z=float(np.sum(S.m * (S.x[0] * S.v[1] - S.x[1] * S.v[0]))),
                max_speed=math.sqrt(float(speed2.max())),
                min_density=float(S.rho.min()), max_density=float(S.rho.max()))


def check_finite(S, step, t):
    """Raise SimulationError naming step, time, quantity and particle at the first NaN/Inf."""
    for name, arr in (("position", S.x), ("velocity", S.v), ("density", S.rho),
                      ("acceleration", S.a), ("internal energy", S.u)):
        bad = ~np.isfinite(arr)
        if bad.any():
            index = np.argwhere(bad)[0][-1]
            raise SimulationError(f"non-finite {name} at step {step}, t = {t:.6g}, "
                                  f"particle ID {S.ids[index]}")


class OutputSchedule:
    """Snapshot times after t = 0: every, 2 every, ... and t_end, computed on demand.

    No list is built: a scene may ask for t_end = 1e9. An output closer to t_end than
    round-off is merged with it.
    """

    def __init__(self, t_end, every):
        self.t_end, self.every = t_end, every
        self.interior = max(0, math.ceil(t_end * (1 - 1e-12) / every) - 1)
        self.count = self.interior + 1

    def time(self, k):
        return (k + 1) * self.every if k < self.interior else self.t_end

    def steps(self, dt):
        """Steps of size dt it takes, each interval's last one shortened."""
        per = lambda length: max(1, math.ceil(length / dt - 1e-9))
        return self.interior * per(self.every) + per(self.t_end - self.interior * self.every)


def resolved_parameters(scene, derived=None):
    """{dotted key: value} of the scene with derived values (lambda, h, ...) in place of 'auto'."""
    d = derived or scene_module(scene.scene).derive(scene)
    params = flatten(scene, skip=foreign_sections(scene))
    params.update({"toy_gravity.lambda": d.lam, "toy_gravity.lambda_rule": str(scene.toy_gravity.lam),
                   "kernel.h": d.h, "kernel.h_rule": str(scene.kernel.h),
                   "exact.lambda": d.lam, "exact.radius": d.radius, "exact.mass": d.mass,
                   "exact.k": scene.eos.k, "exact.n": scene.eos.n})
    params.update(d.extra)
    return params


class Simulation:
    """A scene ready to run: build with Simulation(scene), then run(output_dir) or advance()."""

    def __init__(self, scene):
        self.scene = scene
        module = scene_module(scene.scene)
        self.derived = module.derive(scene)
        self.forces = Forces(scene, self.derived)
        state, self.extra_outputs = module.initial_state(scene, self.derived)
        self.state, _ = self.forces(state)
        if scene.eos.kind == "ideal_gas" and not self.state.u.any():
            # Start an adiabatic gas on its polytrope: u = n k rho^(1/n).
            self.state.u[:] = scene.eos.n * scene.eos.k * self.state.rho ** (1.0 / scene.eos.n)
            self.state, _ = self.forces(self.state)
        self.step, self.time = 0, 0.0
        self.last_snapshot_time = None
        self.outputs = OutputSchedule(scene.time.t_end, scene.output.every)
        self._segment, self._segment_start, self._steps_in_segment = 0, 0.0, 0

    @property
    def adaptive(self):
        return self.scene.time.dt == AUTO

    @property
    def finished(self):
        return self._segment >= self.outputs.count

    def parameters(self):
        """The fully resolved scene: every key, with derived values in place of 'auto'."""
        return resolved_parameters(self.scene, self.derived)

    def courant_dt(self):
        return courant_dt(self.state, self.derived.h, self.scene.time.cfl)

    def next_dt(self):
        """The scene's fixed dt, or with time.dt: auto the Courant and force criteria."""
        if not self.adaptive:
            return self.scene.time.dt
        dt = min(self.courant_dt(), force_dt(self.state, self.derived.h, self.scene.time.force_factor))
        return min(dt, self.outputs.every)

    def courant_warning(self):
        """A message when a fixed dt exceeds the Courant step by COURANT_WARN_FACTOR, else None."""
        if self.adaptive:
            return None
        limit, dt, cfl = self.courant_dt(), self.scene.time.dt, self.scene.time.cfl
        if dt <= COURANT_WARN_FACTOR * limit:
            return None
        return (f"time.dt = {dt:g} is {dt / limit:.1f}x the Courant limit {cfl:g} h/v_sig = "
                f"{limit:.3g} at step {self.step}, t = {self.time:.4g}: the run may go unstable "
                f"or lose accuracy; set time.dt <= {limit:.2g} or time.dt: auto")

    def advance(self):
        """One step; returns (dt taken, whether it landed on an output time).

        A step that would pass the next output time is shortened to land on it, so snapshots
        are exactly at multiples of output.every and the last at t_end. Fixed-dt times are
        counted from the last output time, so they do not accumulate round-off.
        """
        if self.finished:
            raise SimulationError(f"the run already reached t_end = {self.scene.time.t_end:g}")
        dt, t_out = self.next_dt(), self.outputs.time(self._segment)
        if self.adaptive:
            t_next = self.time + dt
        else:
            t_next = self._segment_start + (self._steps_in_segment + 1) * dt
        lands = t_next >= t_out - 1e-9 * dt
        if lands:
            t_next = t_out
        step_dt = t_next - self.time
        self.state = leapfrog_step(self.state, step_dt, self.forces)
        self.step += 1
        self.time = t_next
        if lands:
            self._segment, self._segment_start, self._steps_in_segment = self._segment + 1, t_out, 0
        else:
            self._steps_in_segment += 1
        check_finite(self.state, self.step, self.time)
        return step_dt, lands

    def run_to_end(self):
        """Advance to t_end without writing anything (relaxations, tests)."""
        while not self.finished:
            self.advance()
        return self.state

    def run(self, output_dir, on_step=None, warn=None):
        """Run to t_end writing snapshots and diagnostics.csv into output_dir; returns a summary.

        warn(message) is called once if a fixed time step breaks the Courant condition.
        """
        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        for name, (S, params) in self.extra_outputs.items():
            io.write_snapshot(out / name, S, params["time.t_end"], 0, self.scene.dim, params)
        writer = RunWriter(out, self.parameters(), self.scene.dim)
        started, warned = clock.perf_counter(), warn is None
        with writer:
            writer.diagnostics(self.step, self.time, 0.0, diagnostics(self.state, self.forces))
            self._snapshot(writer)
            while not self.finished:
                dt, lands = self.advance()
                writer.diagnostics(self.step, self.time, dt, diagnostics(self.state, self.forces))
                if lands:
                    self._snapshot(writer)
                if not warned and (message := self.courant_warning()):
                    warn(message)
                    warned = True
                if on_step:
                    on_step(self)
        return dict(steps=self.step, wall=clock.perf_counter() - started,
                    snapshots=writer.snapshots, diagnostics=writer.csv_path)

    def _snapshot(self, writer):
        writer.snapshot(self.state, self.time, self.step)
        self.last_snapshot_time = self.time


class RunWriter:
    """Snapshots and the diagnostics time series of one run."""

    def __init__(self, directory, parameters, dim):
        self.directory, self.parameters, self.dim = Path(directory), parameters, dim
        self.csv_path = self.directory / "diagnostics.csv"
        self.snapshots = []

    def __enter__(self):
        self._file = open(self.csv_path, "w", newline="")
        self._csv = csv.writer(self._file)
        self._csv.writerow(DIAGNOSTICS)
        return self

    def __exit__(self, *exc):
        self._file.close()

    def diagnostics(self, step, t, dt, row):
        self._csv.writerow([step, repr(t), repr(dt)] + [repr(float(row[k])) for k in DIAGNOSTICS[3:]])

    def snapshot(self, S, t, step):
        path = io.snapshot_path(self.directory, len(self.snapshots))
        io.write_snapshot(path, S, t, step, self.dim, self.parameters)
        self.snapshots.append(path)
        self._file.flush()
