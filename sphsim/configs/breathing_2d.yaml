# The 2D n = 1 toy star breathing with v = A r: because (gamma - 1) d = 2, the period is exactly
# pi / sqrt(lambda) at any amplitude (Monaghan & Price 2006).
scene: toy_star
dim: 2
effects: [pressure, toy_gravity]
particles: {n: 1600, seed: 0}
star: {mass: 2.0, radius: 0.75}
eos: {kind: polytropic, k: 0.1, n: 1.0}
toy_gravity: {lambda: auto}
kernel: {kind: truncated_gaussian, h: auto}
initial: {from: "", relax_time: 15.0, relax_nu: 1.0}
perturbation: {kind: homologous, amplitude: 0.5}
time: {t_end: 7.5, dt: auto}
output: {dir: output/breathing_2d, every: 0.1}
