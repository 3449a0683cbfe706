"""Is the machine idle enough to time on? Every benchmark asks before it starts.

Timings on busy cores are not those of the code: a preempted thread stalls its parallel region
and a benchmark reports nonsense ("speed-up 0.02"). So each benchmark checks the load average
first, says so on stderr when other work is running, and records the load with its results.
"""
import os
import sys

# More than half a core's worth of other work (1-minute load average) counts as busy.
BUSY_LOAD = 0.5


def check_load(name):
    """{load_1min, cores, busy}; a warning on stderr when the machine is busy."""
    load = os.getloadavg()[0]
    cores = os.cpu_count() or 1
    busy = load >= BUSY_LOAD
    if busy:
        print(f"{name}: warning: the machine is busy (load average {load:.2f} on {cores} cores before "
              "timing): the numbers below are slower and noisier than on an idle machine", file=sys.stderr)
    return dict(load_1min=round(load, 2), cores=cores, busy=busy)
