"""A run on disk: `Simulation` and its loop, and everything that keeps a run's files whole.

`simulation`: the run loop, resume; `output`: the run folder (names, schedule, writer);
`diagnostics`: the time series; `validity`: the physical checks a step must pass; `lock`: one
run per folder; `interrupts`: signals turned into a clean stop; `faults`: I/O errors in one
line; `threads`: the thread policy; `warm_up`: the first evaluation's signatures handed to the
compile servers.

May import: `sphsim.scene`, `sphsim.io`, `sphsim.engine`, `sphsim.analysis`, `sphsim.errors`.
"""
