"""I/O faults as one line: where a file is going to be written is checked before the work that
produces it (a figure, a movie, a verify table), and an OSError from any layer (h5py, csv,
matplotlib, os) is described by its path and cause."""
import os
from pathlib import Path


class TargetError(ValueError):
    """An output path that cannot be written; the message names it and why."""


def describe_os_error(err, default_path):
    """'cannot write PATH (cause)' from an OSError, whichever layer raised it."""
    path = getattr(err, "filename", None) or default_path
    cause = getattr(err, "strerror", None) or " ".join(str(err).split())[:160] or err.__class__.__name__
    return f"cannot write {path} ({cause})"


def check_file_target(path):
    """Refuse an output file whose folder does not exist or cannot be written, before any work."""
    path = Path(path)
    folder = path.parent
    if path.is_dir():
        raise TargetError(f"{path}: is a folder, expected a file name")
    if not folder.is_dir():
        raise TargetError(f"{path}: no such folder {folder}")
    _probe(folder, path)


def check_folder_target(folder):
    """Create `folder` if needed and check that a file can be written in it."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise TargetError(f"{folder}: exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise TargetError(f"{folder}: cannot create the folder ({err.strerror or err})") from None
    _probe(folder, folder)


def _probe(folder, named):
    probe = folder / f".sphsim-write-test.{os.getpid()}"
    try:
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise TargetError(f"{named}: cannot write there ({err.strerror or err})") from None
