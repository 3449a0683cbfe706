"""DIR/results.csv: one row per finished run, appended and fsync'ed as each run finishes.

Only the client process writes it, so rows never interleave. A sweep killed mid-write leaves at
most a torn last line, which the next start drops: every complete row is a finished run.
"""
import csv
import io
import os
from pathlib import Path

from sphsim.sweep.spec import SweepError

FIXED = ("id", "status")
TRAILING = ("seed", "wall_s")
NOTES = ("error", "folder")


def table_columns(sweep):
    from sphsim.sweep import quantities

    recorded = [c for c in quantities.columns(sweep.record) if c != "wall_s"]
    return [*FIXED, *sweep.varied, *TRAILING, *recorded, *NOTES]


def cell(value):
    """Text of one value: floats as repr, so they read back bitwise."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


class ResultsTable:
    def __init__(self, path, columns):
        self.path, self.columns = Path(path), list(columns)
        self.rows = {}
        if self.path.is_file():
            self._load()

    def _load(self):
        with open(self.path, newline="") as f:
            text = f.read()
        if text and not text.endswith("\n"):   # a torn last row: the run it describes is redone
            text = text[:text.rfind("\n") + 1]
            self._atomic_write(text)
        reader = csv.DictReader(io.StringIO(text))
        if reader.fieldnames != self.columns:
            raise SweepError(f"{self.path}: written by a sweep with other columns "
                             f"({', '.join(reader.fieldnames or [])}); give another --output")
        self.rows = {row["id"]: row for row in reader}

    def drop(self, ids):
        """Forget the rows of `ids` (failed runs about to be retried)."""
        self._rewrite([r for i, r in self.rows.items() if i not in ids])
        self.rows = {i: r for i, r in self.rows.items() if i not in ids}

    def append(self, row):
        if not self.path.is_file():   # written with the first row: a sweep that never ran leaves none
            self._rewrite([])
        with open(self.path, "a", newline="") as f:
            csv.writer(f, lineterminator="\n").writerow([cell(row.get(c)) for c in self.columns])
            f.flush()
            os.fsync(f.fileno())
        self.rows[row["id"]] = {c: cell(row.get(c)) for c in self.columns}

    def _rewrite(self, rows):
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(self.columns)
        writer.writerows([[r.get(c, "") for c in self.columns] for r in rows])
        self._atomic_write(buffer.getvalue())

    def _atomic_write(self, text):
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        with open(tmp, "w", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)


def read_results(path):
    """The rows of a results.csv as dicts of text."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
