# The price of accuracy, case 2: a relaxed 1D star (gamma = 2, no damping) in linear mode m = 2
# (amplitude 0.005); the frequency from the zero crossings of the velocity projected on the mode,
# against the exact omega_2 (analytic.mode_frequency). t_end = 8.6 is about 4 periods.
scene: toystar_1d_modes
set: {perturbation.mode: 2, perturbation.amplitude: 0.005, time.t_end: 8.6, output.every: 0.2}
vary:
  - particles.n: [25, 100, 400, 1600]
    kernel.kind: [truncated_gaussian, cubic_spline]
    kernel.neighbours: [none]
  - {particles.n: [25, 100, 400, 1600], kernel.kind: wendland_c4, kernel.neighbours: auto}
  - {particles.n: 400, kernel.kind: wendland_c4, kernel.neighbours: [6, 10, 16, 24]}
  # Variable h with the auto count: the issue's convergence target (N = 100 against 800).
  - {particles.n: [50, 100, 200, 400, 800], kernel.kind: wendland_c4, kernel.neighbours: auto,
     effects: [[pressure, toy_gravity, variable_h]]}
record: [mode_frequency_error, mode_frequency, wall_s]
plot: {x: particles.n, group: kernel.kind, pareto: mode_frequency_error}
