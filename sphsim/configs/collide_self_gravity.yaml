# Two stars held by their own gravity collide head on (`sphsim collide --gravity self` runs this
# file). Each is an n = 1 polytrope relaxed alone under self-gravity (radius sqrt(pi k / (2 G)) = 1
# whatever its mass), then both fall together; an ideal gas with gamma = 2 (the polytrope's) and
# the energy equation, so that the viscous heating of the impact stays in the total energy.
scene: collision
dim: 3
effects: [pressure, self_gravity, viscosity, energy, variable_h]

star1:
  n: 2000
  mass: 1.0
  radius: 1.0               # where each star's relaxation starts
  seed: 1
  relaxed: ""
star2:
  n: 2000
  mass: 1.0
  radius: 1.0
  seed: 2
  relaxed: ""

collision:
  separation: 3.0           # centres 3 apart: the surfaces 1 apart
  speed: 1.1547005383792515 # parabolic: sqrt(2 G (M1 + M2) / separation), at rest at infinity
  impact_parameter: 0.0     # head on
  relax_time: 4.0
  relax_nu: 1.0

eos:
  kind: ideal_gas
  k: 0.6366197723675814     # 2 / pi: R = 1 with G = 1 (the stars relax with P = k rho^2)
  n: 1.0
  gamma: auto               # 1 + 1/n = 2

gravity:
  G: 1.0
  opening_angle: 0.5
  method: tree

viscosity:
  alpha: 1.0
  beta: 2.0

kernel:
  kind: wendland_c4
  h: auto

time:
  t_end: 6.0
  dt: auto
  cfl: 0.3
  force_factor: 0.25

output:
  dir: output/collide_self_gravity
  every: 0.1
