"""SIGINT and SIGTERM from the first moment of a run to its end: one line and exit 130.

Before the run loop (reading the scene, numba loading or compiling, a collision's relaxation)
nothing has been written, so a signal stops at once: the handler raises KeyboardInterrupt,
which the command turns into its one line. Once the loop runs, the handler only raises a flag
that the loop checks after each step, so the step finishes and its state is saved whole.
A signal that something swallowed before the loop (a library catching KeyboardInterrupt) is
still seen: `pending` stays True and the command stops before the first step.
"""
import signal

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopSignals:
    def __init__(self):
        self.caught, self._deferred = [], False
        self._previous = {sig: signal.signal(sig, self._handle) for sig in SIGNALS}

    def _handle(self, signum, frame):
        self.caught.append(signum)
        if not self._deferred:
            raise KeyboardInterrupt

    def defer(self):
        """From now on a signal only raises the flag (the run loop asks `stop()` after each step)."""
        self._deferred = True

    @property
    def pending(self):
        return bool(self.caught)

    def stop(self):
        return bool(self.caught)

    def restore(self):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
