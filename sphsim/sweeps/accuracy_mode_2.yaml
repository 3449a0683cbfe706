# The price of accuracy, case 2: a relaxed 1D star (gamma = 2, no damping) in linear mode m = 2;
# the frequency from the zero crossings of the velocity projected on the mode, against the exact
# omega_2 (analytic.mode_frequency). t_end = 8.6 is about 4 periods.
scene: toystar_1d_modes
set: {perturbation.mode: 2, time.t_end: 8.6, output.every: 0.2}
vary:
  - particles.n: [25, 50, 100, 200, 400, 800, 1600, 3200]
    kernel.kind: [truncated_gaussian, cubic_spline, wendland_c2]
  - {particles.n: 400, kernel.kind: cubic_spline, kernel.h_factor: [0.8, 1.3, 1.6]}
  - {particles.n: 400, kernel.kind: cubic_spline, time.cfl: [0.15, 0.6]}
  # Fixed against variable smoothing length (smaller N: variable h costs several times more per
  # step on the star, whose edge takes the largest h, which the cells follow).
  - {particles.n: [50, 100, 200, 400], kernel.kind: cubic_spline, effects: [[pressure, toy_gravity, variable_h]]}
record: [mode_frequency_error, mode_frequency, wall_s]
plot: {x: particles.n, group: kernel.kind, pareto: mode_frequency_error}
