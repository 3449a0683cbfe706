"""Physical validity during a run, beside the NaN stop (simulation.check_finite).

A state with negative internal energy or pressure, or a particle farther from the origin than
checks.max_extent times the largest distance at the start of the run (default 1000: the
particles of the shipped scenes stay within a few times their start), stops the run like a NaN:
the failed state is saved and the last good snapshot kept. Total energy drifting from its value
at the start by more than checks.energy_drift (a fraction of the energies' magnitudes; default
0.1, as Phantom's abort; 0 turns it off) warns once, in scenes that conserve energy: without
damping, and without viscosity unless the energy effect heats the gas with what it dissipates.
"""
import numpy as np


class InvalidState(ArithmeticError):
    """An unphysical state; simulation turns it into its SimulationError."""


def extent_limit(S, factor):
    """The distance from the origin no particle may pass (inf when factor is 0)."""
    if not factor:
        return np.inf
    start = float(np.sqrt((S.x * S.x).sum(axis=0)).max()) if S.m.size else 0.0
    return factor * max(start, float(S.h.max()) if S.m.size else 1.0)


def check_valid(S, step, t, limit):
    """Raise InvalidState naming step, time, quantity and particle of the first violation."""
    where = f"at step {step}, t = {t:.6g}"
    for name, arr in (("internal energy", S.u), ("pressure", S.P)):
        if arr.size and arr.min() < 0:
            i = int(np.argmin(arr))
            raise InvalidState(f"negative {name} {where}, particle ID {S.ids[i]} ({name} = {arr[i]:.4g})")
    r2 = (S.x * S.x).sum(axis=0)
    if r2.size and r2.max() > limit * limit:
        i = int(np.argmax(r2))
        raise InvalidState(f"particle ID {S.ids[i]} at distance {np.sqrt(r2[i]):.4g} {where}, beyond "
                           f"checks.max_extent x the starting extent = {limit:.4g}")


def conserves_energy(effects):
    return "damping" not in effects and ("viscosity" not in effects or "energy" in effects)


class EnergyDrift:
    """warn-once check of ``|E - E0|`` against ``tolerance x (|kinetic| + |internal| + |potential|)`` at t0."""

    def __init__(self, first_row, tolerance, effects):
        self.active = bool(tolerance) and conserves_energy(effects)
        self.tolerance, self.e0 = tolerance, first_row["total_energy"]
        self.scale = sum(abs(first_row[k]) for k in ("kinetic_energy", "internal_energy", "potential_energy"))

    def message(self, row, step, t):
        """A warning the first time the drift passes the tolerance, else None."""
        if not self.active or self.scale <= 0:
            return None
        drift = abs(row["total_energy"] - self.e0) / self.scale
        if drift <= self.tolerance:
            return None
        self.active = False
        return (f"total energy drifted by {drift:.3g} of its magnitude at the start (checks.energy_drift = "
                f"{self.tolerance:g}) at step {step}, t = {t:.4g}; a smaller time.dt or time.dt: auto "
                "conserves it better")
