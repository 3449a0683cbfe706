# A star held by its own gravity: the n = 1 polytrope (P = K rho^2) relaxes with damping into
# the exact Lane-Emden profile rho_c sin(xi)/xi, R = sqrt(pi K / (2 G)) (sphsim verify --case polytrope).
scene: polytrope
dim: 3
effects: [pressure, self_gravity, damping, variable_h]
particles:
  n: 10000
star:
  mass: 1.0
  radius: 1.0                 # where the start is placed (the exact radius is sqrt(pi k / (2 G)))
eos:
  kind: polytropic
  k: 0.6366197723675814       # 2 / pi: R = 1 with G = 1
  n: 1.0
gravity:
  G: 1.0
  opening_angle: 0.5
  method: tree
damping:
  nu: 1.0
kernel:
  kind: wendland_c4
  h: auto
time:
  t_end: 8.0
  dt: auto
output:
  dir: output/polytrope
  every: 1.0
