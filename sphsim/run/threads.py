"""The thread policy: what holds up on a machine whose cores other work is using too.

numba's OpenMP threads spin-wait at the end of every parallel region (about ten per step), so a
thread the OS preempts stalls its partner while the partner burns its time slice. Measured on
2 cores beside other work (load average 8-9, collapse scene, 500 steps, whole process): the
spinning default 16.4 s, GOMP_SPINCOUNT=10000 11.8 s, the workqueue layer 13.9 s, passive
waiting 4.0 s, one thread 4.5 s. So:

- OMP_WAIT_POLICY=PASSIVE unless the user set a wait policy: it must be in the environment
  before numba starts its thread pool, which is why sphsim sets it on import.
- One thread below SERIAL_BELOW particles, where a step is a fraction of a millisecond and
  waking a second thread costs more than it saves; `--threads` overrides either way.
"""
import os

# Below this many particles a run uses one thread (docs/performance.md: at N = 1e3 two threads
# gained 1.2x even with spinning threads on an idle machine, at 1e4 1.85x).
SERIAL_BELOW = 2000


def set_wait_policy():
    """Passive OpenMP waiting unless the environment chose already (call before numba's pool starts)."""
    if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
        os.environ["OMP_WAIT_POLICY"] = "PASSIVE"


def default_threads(n_particles, cores):
    """Threads for a run of n_particles when --threads is not given."""
    return 1 if n_particles < SERIAL_BELOW else cores
