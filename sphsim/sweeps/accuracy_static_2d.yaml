# The price of accuracy, case 1: the 2D damped collapse settles into the exact toy star; its
# relative L1 density error (r < 0.8 R) against the wall time of the run. benchmarks/accuracy_cost.py
# runs this with the mode and Sod sweeps beside it for the README's figure.
scene: collapse
set: {time.dt: auto, time.t_end: 20.0, output.every: 20.0}
vary:
  - particles.n: [100, 200, 400, 800, 1600, 3200, 6400, 12800]   # two decades per kernel
    kernel.kind: [truncated_gaussian, cubic_spline, wendland_c2]
  - {particles.n: 1600, kernel.kind: cubic_spline, kernel.h_factor: [0.8, 1.3, 1.6]}
  - {particles.n: 1600, kernel.kind: cubic_spline, time.cfl: [0.15, 0.6]}
  # Fixed against variable smoothing length (smaller N: variable h costs several times more per
  # step on the star, whose edge takes the largest h, which the cells follow).
  - {particles.n: [100, 200, 400, 800], kernel.kind: truncated_gaussian,
     effects: [[pressure, toy_gravity, damping, variable_h]]}
record: [profile_error, wall_s]
plot: {x: particles.n, group: kernel.kind, pareto: profile_error}
