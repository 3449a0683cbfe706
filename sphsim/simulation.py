"""Simulation: particles, the scene's effects, the leapfrog integrator and the writers."""
import csv
import math
import time as clock
from pathlib import Path

import numpy as np

from sphsim import io, kernels, physics
from sphsim.config import flatten
from sphsim.neighbours.cell_list import build_cells
from sphsim.particles import permute
from sphsim.scenes import scene_module
from sphsim.scheme import load_scheme_module

DIAGNOSTICS = ["step", "time", "dt", "kinetic_energy", "internal_energy", "potential_energy",
               "total_energy", "momentum_x", "momentum_y", "momentum_z", "angular_momentum_z",
               "max_speed", "min_density", "max_density"]

# Cells are a hair wider than the kernel support so that rounding in (x - x_min)/size can never
# put two particles closer than the support into non-adjacent cells.
_CELL_MARGIN = 1.0 + 1e-10


COURANT = 0.3            # C in dt <= C h / c (Monaghan 1997)
COURANT_WARN_FACTOR = 5.0   # measured on damped collapses: 4.4x the C = 0.3 limit still converged, 9x did not


class SimulationError(RuntimeError):
    """A run that cannot go on (a non-finite value); the message says where and when."""


class Forces:
    """Evaluates density, pressure and accelerations with exactly the scene's effects."""

    def __init__(self, scene, derived):
        kmod = kernels.kernel_module(scene.kernel.kind)
        effects = [physics.effect_module(name) for name in scene.effects]
        self.needs_eos = any(mod.NEEDS_EOS for mod in effects)
        eos_name = scene.eos.kind if self.needs_eos else None
        self.module = load_scheme_module(scene.kernel.kind, scene.dim, scene.effects, eos_name)
        self.params = tuple(mod.params(scene, derived) for mod in effects)
        self.potentials = [(mod.potential_energy, prm) for mod, prm in zip(effects, self.params)
                           if hasattr(mod, "potential_energy")]
        self.eos_params = physics.eos_module(eos_name).params(scene, derived) if eos_name else None
        self.dim, self.h = scene.dim, derived.h
        self.cut = kmod.SUPPORT * derived.h
        sigma = kmod.SIGMA[scene.dim - 1]
        self.wnorm = sigma / derived.h**scene.dim
        self.gnorm = sigma / derived.h ** (scene.dim + 2)

    def __call__(self, S):
        """(S re-ordered by cell with rho, P, u, cs, a, dudt filled in, the order used)."""
        cells = build_cells(S.x, self.dim, self.cut * _CELL_MARGIN)
        S = permute(S, cells.order)
        geometry = (cells.cell_of, cells.rows, self.h)
        self.module.density(S, *geometry, self.wnorm, self.cut**2)
        if self.needs_eos:
            self.module.equation_of_state(S, self.eos_params)
        self.module.accelerations(S, *geometry, self.wnorm, self.gnorm, self.cut**2, *self.params)
        return S, cells.order

    def potential_energy(self, S):
        return sum(energy(S, prm) for energy, prm in self.potentials)


def leapfrog_step(S, dt, forces):
    """Kick-drift-kick (symplectic for position-only forces).

    Velocity-dependent terms (damping) see the predicted v_{n+1} = v_{n+1/2} + a_n dt/2.
    """
    v_half = S.v + 0.5 * dt * S.a
    S.x[:] += dt * v_half
    S.v[:] = v_half + 0.5 * dt * S.a
    S, order = forces(S)
    S.v[:] = v_half[:, order] + 0.5 * dt * S.a
    return S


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
                      ("acceleration", S.a)):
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
        """Steps of size dt it takes, each interval's last one shortened (for progress bars)."""
        per = lambda length: max(1, math.ceil(length / dt - 1e-9))
        return self.interior * per(self.every) + per(self.t_end - self.interior * self.every)


class Simulation:
    """A scene ready to run: build with Simulation(scene), then run(output_dir)."""

    def __init__(self, scene):
        self.scene = scene
        self.derived = scene_module(scene.scene).derive(scene)
        self.forces = Forces(scene, self.derived)
        self.state, _ = self.forces(scene_module(scene.scene).initial_state(scene, self.derived))
        self.step, self.time = 0, 0.0
        self.last_snapshot_time = None
        self.outputs = OutputSchedule(scene.time.t_end, scene.output.every)
        self._segment, self._segment_start, self._steps_in_segment = 0, 0.0, 0
        self.n_steps = self.outputs.steps(scene.time.dt)

    def parameters(self):
        """The fully resolved scene: every key, with derived values in place of 'auto'."""
        params = flatten(self.scene)
        params.update({"toy_gravity.lambda": self.derived.lam, "kernel.h": self.derived.h,
                       "kernel.h_rule": str(self.scene.kernel.h),
                       "toy_gravity.lambda_rule": str(self.scene.toy_gravity.lam),
                       "particles.mass": self.derived.particle_mass,
                       "star.equilibrium_radius": self.derived.radius})
        return params

    def courant_dt(self):
        """C h / max(c): the largest stable step for the sound speed now (inf without pressure)."""
        c_max = float(self.state.cs.max()) if self.state.cs.size else 0.0
        return COURANT * self.derived.h / c_max if c_max > 0 else math.inf

    def courant_warning(self):
        """A message when the fixed dt exceeds the Courant limit by COURANT_WARN_FACTOR, else None."""
        limit, dt = self.courant_dt(), self.scene.time.dt
        if dt <= COURANT_WARN_FACTOR * limit:
            return None
        return (f"time.dt = {dt:g} is {dt / limit:.1f}x the Courant limit 0.3 h/c = {limit:.3g} "
                f"at step {self.step}, t = {self.time:.4g}: the run may go unstable or lose accuracy; "
                f"set time.dt <= {limit:.2g}")

    def advance(self):
        """One step of the scene's dt; (dt taken, whether it landed on an output time).

        A step that would pass the next output time is shortened to land on it, so snapshots
        are exactly at multiples of output.every and the last at t_end. Times are counted from
        the last output time, so they do not accumulate round-off.
        """
        if self.finished:
            raise SimulationError(f"the run already reached t_end = {self.scene.time.t_end:g}")
        dt, t_out = self.scene.time.dt, self.outputs.time(self._segment)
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

    @property
    def finished(self):
        return self._segment >= self.outputs.count

    def _snapshot(self, writer):
        writer.snapshot(self.state, self.time, self.step)
        self.last_snapshot_time = self.time

    def run(self, output_dir, on_step=None, warn=None):
        """Run to t_end writing snapshots and diagnostics.csv into output_dir; returns a summary.

        warn(message) is called once if the fixed time step breaks the Courant condition.
        """
        out = Path(output_dir)
        out.mkdir(parents=True, exist_ok=True)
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
