# The price of accuracy, case 3: the Sod shock tube at t = 0.2, relative L1 density error
# (|x| < 0.5) against the exact Riemann solution.
scene: sod
set: {output.every: 0.2}
vary:
  - shock_tube.n_left: [50, 100, 200, 400, 800, 1600, 3200, 6400]
    kernel.kind: [truncated_gaussian, cubic_spline, wendland_c2]
  - {shock_tube.n_left: 800, kernel.kind: cubic_spline, kernel.h_factor: [0.8, 1.3, 1.6]}
  - {shock_tube.n_left: 800, kernel.kind: cubic_spline, time.cfl: [0.15, 0.6]}
  # Fixed against variable smoothing length (smaller N: variable h costs several times more per
  # step on the star, whose edge takes the largest h, which the cells follow).
  - {shock_tube.n_left: [100, 200, 400, 800, 1600], kernel.kind: cubic_spline, effects: [[pressure, viscosity, energy, variable_h]]}
record: [sod_density_error, sod_velocity_error, sod_pressure_error, wall_s]
plot: {x: shock_tube.n_left, group: kernel.kind, pareto: sod_density_error}
