"""Simulation: a scene's particles and forces, the run loop, snapshots and diagnostics."""
import csv
import math
import os
import time as clock
from pathlib import Path

import numpy as np

from sphsim import io
from sphsim.config import AUTO, flatten, foreign_sections
from sphsim.forces import Forces
from sphsim.integrators import courant_dt, force_dt, leapfrog_step
from sphsim.neighbours.cell_list import CellListError
from sphsim.particles import Particles
from sphsim.physics import smoothing_sections
from sphsim.scenes import scene_module

DIAGNOSTICS = ["step", "time", "dt", "kinetic_energy", "internal_energy", "potential_energy",
               "total_energy", "momentum_x", "momentum_y", "momentum_z", "angular_momentum_z",
               "max_speed", "min_density", "max_density"]

# Warn past 5x the Courant step: measured on damped collapses, 4.4x still converged, 9x did not.
COURANT_WARN_FACTOR = 5.0


class SimulationError(RuntimeError):
    """A run that cannot go on (a non-finite value); the message says where and when."""


class RunInterrupted(RuntimeError):
    """The run was asked to stop (a signal); its state is in `path`."""

    def __init__(self, path, step, time):
        super().__init__(f"interrupted at step {step}, t = {time:.6g}; state saved in {path}")
        self.path, self.step, self.time = path, step, time


RESTART_FILE = "restart.h5"


# Measured peak RSS per particle at N = 1e6 was 350 (2D) to 380 (3D) bytes; with margin:
BYTES_PER_PARTICLE = 400


def available_memory():
    """Bytes of memory available now (MemAvailable), or physical memory where that is unknown."""
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check_memory(scene):
    """Refuse a scene whose particles cannot fit in this machine's memory, before allocating."""
    from sphsim.config import ConfigError

    n = scene_module(scene.scene).particle_count(scene)
    need, have = n * BYTES_PER_PARTICLE, available_memory()
    if need > have:
        raise ConfigError(f"{scene_module(scene.scene).COUNT_KEY}: {n:.4g} particles need about "
                          f"{need / 2**30:.3g} GiB, this machine has {have / 2**30:.3g} GiB available")


def state_from_snapshot(snap):
    """The Particles a snapshot holds, in its stored order (which a resumed run must keep)."""
    d = snap.data
    rho = d["rho"]
    with np.errstate(divide="ignore", invalid="ignore"):
        p_rho2 = np.where(rho > 0, d["P"] / (rho * rho), 0.0)
    return Particles(x=d["x"].copy(), v=d["v"].copy(), a=d["a"].copy(), m=d["m"].copy(),
                     rho=rho.copy(), P=d["P"].copy(), P_rho2=p_rho2, u=d["u"].copy(),
                     cs=d["cs"].copy(), dudt=d["dudt"].copy(), vsig=d["vsig"].copy(),
                     h=d["h"].copy(), omega=np.ones(rho.size), ids=d["ids"].astype(np.int64))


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
    for section, values in smoothing_sections(scene, d)[1].items():   # the smoothing scheme's, resolved
        params.update({f"{section}.{k}": v for k, v in values.items()})
    return params


class Simulation:
    """A scene ready to run: build with Simulation(scene), then run(output_dir) or advance()."""

    def __init__(self, scene, start=None):
        """The scene's initial state, or with `start` (a Snapshot written by a run of this scene)
        the run resumed exactly where that snapshot left it."""
        self.scene = scene
        module = scene_module(scene.scene)
        self.derived = module.derive(scene)
        self.forces = Forces(scene, self.derived)
        self.outputs = OutputSchedule(scene.time.t_end, scene.output.every)
        self.resumed_from, self.extra_outputs = start, {}
        self.last_snapshot_time = None
        if start is not None:
            self._resume(start)
            return
        state, self.extra_outputs = module.initial_state(scene, self.derived)
        self.state = self.forces(state)
        if scene.eos.kind == "ideal_gas" and not self.state.u.any():
            # Start an adiabatic gas on its polytrope: u = n k rho^(1/n).
            self.state.u[:] = scene.eos.n * scene.eos.k * self.state.rho ** (1.0 / scene.eos.n)
            self.state = self.forces(self.state)
        self.step, self.time = 0, 0.0
        self._segment, self._segment_start, self._steps_in_segment = 0, 0.0, 0
        self.next_snapshot = 0
        check_finite(self.state, 0, 0.0)

    def _resume(self, snap):
        sched = snap.schedule
        self.state = state_from_snapshot(snap)
        self.step, self.time = snap.step, snap.time
        self._segment, self._segment_start = int(sched["segment"]), float(sched["segment_start"])
        self._steps_in_segment = int(sched["steps_in_segment"])
        self.next_snapshot = int(sched["next_snapshot"])
        self.last_snapshot_time = snap.time

    def schedule(self):
        """Where the run stands in its output schedule (stored in snapshots for --resume)."""
        return dict(segment=self._segment, segment_start=self._segment_start,
                    steps_in_segment=self._steps_in_segment, next_snapshot=self.next_snapshot)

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
        return courant_dt(self.state, self.scene.time.cfl)

    def next_dt(self, courant=None):
        """The scene's fixed dt, or with time.dt: auto the Courant, force and effect criteria
        (`courant`: the Courant step if the caller has it already)."""
        if not self.adaptive:
            return self.scene.time.dt
        factor = self.scene.time.force_factor
        courant = self.courant_dt() if courant is None else courant
        dt = min(courant, force_dt(self.state, factor), self.forces.max_dt(factor))
        return min(dt, self.outputs.every)

    def courant_warning(self):
        """A message when a fixed dt exceeds the Courant step, or the step an effect's own
        timescale allows (toy gravity's oscillation, damping's decay), by COURANT_WARN_FACTOR;
        else None."""
        if self.adaptive:
            return None
        limit, dt, cfl = self.courant_dt(), self.scene.time.dt, self.scene.time.cfl
        where = f"at step {self.step}, t = {self.time:.4g}: the run may go unstable or lose accuracy"
        if dt > COURANT_WARN_FACTOR * limit:
            return (f"time.dt = {dt:g} is {dt / limit:.1f}x the Courant limit {cfl:g} h/v_sig = "
                    f"{limit:.3g} {where}; set time.dt <= {limit:.2g} or time.dt: auto")
        # The effects' own limits do not change during a run (unlike the Courant step), and a
        # step past them fails whatever the resolution: e.g. toy gravity with a huge lambda.
        own = self.forces.max_dt(self.scene.time.force_factor)
        if dt > COURANT_WARN_FACTOR * own:
            return (f"time.dt = {dt:g} is {dt / own:.1f}x the step the effects' own timescales allow "
                    f"(time.force_factor / sqrt(lambda) or / nu = {own:.3g}) {where}; set "
                    f"time.dt <= {own:.2g} or time.dt: auto")
        return None

    def advance(self):
        """One step; returns (dt taken, whether it landed on an output time).

        A step that would pass the next output time is shortened to land on it, so snapshots
        are exactly at multiples of output.every and the last at t_end. Fixed-dt times are
        counted from the last output time, so they do not accumulate round-off.
        """
        if self.finished:
            raise SimulationError(f"the run already reached t_end = {self.scene.time.t_end:g}")
        limit = self.courant_dt()
        dt, t_out = self.next_dt(limit), self.outputs.time(self._segment)
        if self.adaptive:
            t_next = self.time + dt
        else:
            t_next = self._segment_start + (self._steps_in_segment + 1) * dt
        lands = t_next >= t_out - 1e-9 * dt
        if lands:
            t_next = t_out
        step_dt = t_next - self.time
        courant_number = step_dt / limit * self.scene.time.cfl if limit > 0 else math.inf
        try:
            self.state = leapfrog_step(self.state, step_dt, self.forces)
        except CellListError as err:   # positions went non-finite or flew absurdly far apart
            self.step, self.time = self.step + 1, t_next   # self.state holds the failed drift
            check_finite(self.state, self.step, self.time)
            raise SimulationError(f"{err} at step {self.step}, t = {t_next:.6g}") from None
        self.step += 1
        self.time = t_next
        if lands:
            self._segment, self._segment_start, self._steps_in_segment = self._segment + 1, t_out, 0
        else:
            self._steps_in_segment += 1
        try:
            check_finite(self.state, self.step, self.time)
        except SimulationError as err:
            if courant_number > self.scene.time.cfl and math.isfinite(courant_number):
                limit = self.scene.time.cfl / courant_number * step_dt
                raise SimulationError(
                    f"{err}; the step had Courant number dt v_sig / h = {courant_number:.3g} "
                    f"(stable below ~{self.scene.time.cfl:g}): set time.dt <= {limit:.2g} or "
                    f"time.dt: auto") from None
            raise
        return step_dt, lands

    def run_to_end(self):
        """Advance to t_end without writing anything (relaxations, tests)."""
        while not self.finished:
            self.advance()
        return self.state

    def run(self, output_dir, on_step=None, warn=None, stop=None):
        """Run to t_end writing snapshots and diagnostics.csv into output_dir; returns a summary.

        warn(message) is called once if a fixed time step breaks the Courant condition, and once
        if variable smoothing lengths fail to settle (h at a bound, or no convergence).
        stop() is asked after every step; when it says True the state goes to restart.h5 and
        RunInterrupted is raised. A non-finite state is saved as failed_step_NNNNNN.h5 beside the
        snapshots before SimulationError propagates. A run built from a snapshot continues the
        run in output_dir where that snapshot left it.
        """
        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
        resuming = self.resumed_from is not None
        for name, (S, params) in self.extra_outputs.items():
            io.write_snapshot(out / name, S, params["time.t_end"], 0, self.scene.dim, params)
        writer = RunWriter(out, self.parameters(), self.scene.dim,
                           resume_step=self.step if resuming else None)
        started, warned, warned_h = clock.perf_counter(), warn is None, warn is None
        with writer:
            if not resuming:
                writer.diagnostics(self.step, self.time, 0.0, diagnostics(self.state, self.forces))
                self._snapshot(writer)
            while not self.finished:
                try:
                    dt, lands = self.advance()
                except SimulationError:
                    writer.write(f"failed_step_{self.step:06d}.h5", self.state, self.time, self.step)
                    raise
                writer.diagnostics(self.step, self.time, dt, diagnostics(self.state, self.forces))
                if lands:
                    self._snapshot(writer)
                if not warned and (message := self.courant_warning()):
                    warn(message)
                    warned = True
                if not warned_h and (message := self.forces.smoothing_report):
                    warn(f"{message} at step {self.step}, t = {self.time:.4g}")
                    warned_h = True
                if on_step:
                    on_step(self)
                if stop is not None and not self.finished and stop():
                    path = writer.write(RESTART_FILE, self.state, self.time, self.step, self.schedule())
                    raise RunInterrupted(path, self.step, self.time)
        (out / RESTART_FILE).unlink(missing_ok=True)
        return dict(steps=self.step, wall=clock.perf_counter() - started,
                    snapshots=writer.snapshots, diagnostics=writer.csv_path)

    def _snapshot(self, writer):
        self.next_snapshot += 1
        path = io.snapshot_path(writer.directory, self.next_snapshot - 1)
        writer.write(path.name, self.state, self.time, self.step, self.schedule())
        writer.snapshots.append(path)
        self.last_snapshot_time = self.time


class RunWriter:
    """Snapshots and the diagnostics time series of one run (appended to when resuming)."""

    def __init__(self, directory, parameters, dim, resume_step=None):
        self.directory, self.parameters, self.dim = Path(directory), parameters, dim
        self.csv_path = self.directory / "diagnostics.csv"
        self.resume_step = resume_step
        self.snapshots = []

    def __enter__(self):
        for leftover in self.directory.glob(".*.tmp*"):   # a killed writer's half-written file
            leftover.unlink(missing_ok=True)
        if self.resume_step is None:
            self._file = open(self.csv_path, "w", newline="")
            csv.writer(self._file).writerow(DIAGNOSTICS)
        else:
            self._truncate_csv(self.resume_step)
            self._file = open(self.csv_path, "a", newline="")
        self._csv = csv.writer(self._file)
        return self

    def __exit__(self, *exc):
        self._file.close()

    def _truncate_csv(self, last_step):
        """Keep the header and the complete rows up to last_step: a killed run may have written
        rows past its last snapshot, or half a row."""
        kept = []
        if self.csv_path.is_file():
            lines = self.csv_path.read_text().splitlines(keepends=True)
            kept = lines[:1]
            for line in lines[1:]:
                step = line.split(",", 1)[0]
                if not line.endswith("\n") or not step.isdigit() or int(step) > last_step:
                    break
                kept.append(line)
        if not kept:
            kept = [",".join(DIAGNOSTICS) + "\r\n"]
        tmp = self.csv_path.with_name(f".{self.csv_path.name}.tmp")
        tmp.write_text("".join(kept))
        os.replace(tmp, self.csv_path)

    def diagnostics(self, step, t, dt, row):
        self._csv.writerow([step, repr(t), repr(dt)] + [repr(float(row[k])) for k in DIAGNOSTICS[3:]])

    def write(self, name, S, t, step, schedule=None):
        """Write a snapshot file `name` in the run folder; diagnostics are flushed with it."""
        self._file.flush()
        os.fsync(self._file.fileno())
        path = self.directory / name
        io.write_snapshot(path, S, t, step, self.dim, self.parameters, schedule)
        return path
