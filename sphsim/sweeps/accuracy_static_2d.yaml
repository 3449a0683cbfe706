# The price of accuracy, case 1: the 2D damped collapse settles into the exact toy star; its
# relative L1 density error (r < 0.8 R) against the wall time of the run. benchmarks/accuracy_cost.py
# runs this with the mode and Sod sweeps beside it for the README's figure.
scene: collapse
set: {time.dt: auto, time.t_end: 20.0, output.every: 20.0}
vary:
  # The lecture's h rule (about 11 neighbours inside the support at any N): errors stop falling.
  - particles.n: [100, 400, 1600, 6400]
    kernel.kind: [truncated_gaussian, cubic_spline]
    kernel.neighbours: [none]
  # The neighbour count growing with N (kernel.neighbours: auto), on a kernel that does not pair.
  - {particles.n: [100, 400, 1600, 6400], kernel.kind: wendland_c4, kernel.neighbours: auto}
  # The neighbour axis at one N.
  - {particles.n: 1600, kernel.kind: wendland_c4, kernel.neighbours: [16, 26, 40, 64, 100]}
  - {particles.n: 1600, kernel.kind: wendland_c4, kernel.neighbours: auto, time.cfl: [0.15, 0.6]}
  # Fixed against variable smoothing length at the same auto neighbour count.
  - {particles.n: [100, 400, 1600], kernel.kind: wendland_c4, kernel.neighbours: auto,
     effects: [[pressure, toy_gravity, damping, variable_h]]}
record: [profile_error, wall_s]
plot: {x: particles.n, group: kernel.kind, pareto: profile_error}
