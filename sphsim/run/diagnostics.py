"""The diagnostics time series: conserved quantities and extremes, one row per step.

Written by the run into diagnostics.csv (every float with repr, so it reads back exactly) and
read back as numpy columns by read_diagnostics.
"""
import csv
import math
from pathlib import Path

import numpy as np

DIAGNOSTICS_FILE = "diagnostics.csv"
DIAGNOSTICS = ["step", "time", "dt", "kinetic_energy", "internal_energy", "potential_energy",
               "total_energy", "momentum_x", "momentum_y", "momentum_z", "angular_momentum_z",
               "max_speed", "min_density", "max_density"]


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


def read_diagnostics(folder):
    """{column: numpy array} of a run's diagnostics.csv (`folder` the run folder, or the file):
    `step` as integers, every other column as the float64 values written."""
    from sphsim.errors import SphsimError

    path = Path(folder)
    if path.is_dir():
        path = path / DIAGNOSTICS_FILE
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        header, body = rows[0], rows[1:]
        columns = {name: [row[k] for row in body] for k, name in enumerate(header)}
        return {name: np.array(values, dtype=np.int64 if name == "step" else np.float64)
                for name, values in columns.items()}
    except (OSError, IndexError, ValueError) as err:
        raise SphsimError(f"{path}: not a readable diagnostics file ({err.__class__.__name__})") from None
