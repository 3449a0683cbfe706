# 1D linear mode frequencies against resolution: modes m = 1, 2, 3 of the relaxed 1D star,
# N from 25 to 800, three random placements each (particles.seed 0, 1, 2).
scene: toystar_1d_modes
set: {time.t_end: 12.0, output.every: 0.2}
vary:
  particles.n: {start: 25, stop: 800, num: 6, log: true}
  perturbation.mode: [1, 2, 3]
repeats: 3
seed_key: particles.seed
record: [mode_frequency_error, mode_frequency, mode_frequency_exact, wall_s]
plot: {x: particles.n, group: perturbation.mode}
