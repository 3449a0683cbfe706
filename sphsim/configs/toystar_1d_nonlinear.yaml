# A relaxed 1D toy star given v = A x: the exact nonlinear (homologous) solution follows the
# H, C, A equations of Monaghan & Price (2004), integrated with scipy for the comparison.
scene: toy_star
dim: 1
effects: [pressure, toy_gravity]
particles: {n: 200, seed: 0}
star: {mass: 2.0, radius: 0.75}
eos: {kind: polytropic, k: 0.1, n: 1.0}
toy_gravity: {lambda: auto}
kernel: {kind: truncated_gaussian, h: auto}
initial: {from: "", relax_time: 15.0, relax_nu: 1.0}
perturbation: {kind: homologous, amplitude: 0.3}
time: {t_end: 9.0, dt: auto}
output: {dir: output/toystar_1d_nonlinear, every: 0.1}
