"""What every sphsim command shares: one-line errors with their exit status, the backend the
CLI draws with, the check of an output path, and reading a snapshot named on the command line."""
import click


class OneLineError(click.ClickException):
    """Printed as one 'Error: ...' line whatever the message holds (a path with a newline)."""

    def __init__(self, message):
        super().__init__(" ".join(str(message).splitlines()))


class InputError(OneLineError):
    """Bad input: exit status 2."""

    exit_code = 2


class RunFailed(OneLineError):
    exit_code = 1


class Interrupted(OneLineError):
    """A signal ended the command: exit status 130, as a shell reports SIGINT."""

    exit_code = 130


def _agg():
    """The CLI draws to files only: a non-interactive backend, chosen here, never by the library."""
    import matplotlib

    matplotlib.use("Agg")


def _check_target(path, folder=False):
    """An output path that cannot be written is bad input: one line, exit 2, before any work."""
    from sphsim.run.faults import TargetError, check_file_target, check_folder_target

    try:
        (check_folder_target if folder else check_file_target)(path)
    except TargetError as err:
        raise InputError(f"--output: {err}") from None


def _read(snapshot):
    from sphsim.io.snapshot import SnapshotError, read_snapshot

    try:
        return read_snapshot(snapshot)
    except SnapshotError as err:
        raise InputError(str(err)) from None
