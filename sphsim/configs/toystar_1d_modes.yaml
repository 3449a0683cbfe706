# A relaxed 1D toy star (gamma = 2, n = 1) perturbed in linear mode m, with no damping.
# Exact frequency (Monaghan & Price 2004): omega_m^2 = lambda (m + 1)(m + 2)/2.
# Start from a saved relaxed star with --set initial.from=PATH instead of relaxing again.
scene: toy_star
dim: 1
effects: [pressure, toy_gravity]
particles: {n: 200, seed: 0}
star: {mass: 2.0, radius: 0.75}
eos: {kind: polytropic, k: 0.1, n: 1.0}
toy_gravity: {lambda: auto}
kernel: {kind: truncated_gaussian, h: auto}
initial:
  from: ""
  relax_time: 15.0          # damped collapse (nu = relax_nu) before t = 0
  relax_nu: 1.0
perturbation:
  kind: mode
  mode: 1                   # 1 = breathing, 2, 3, ...: v = amplitude P'_(m+1)(x/R)
  amplitude: 0.02
time: {t_end: 12.0, dt: auto}
output: {dir: output/toystar_1d_modes, every: 0.1}
