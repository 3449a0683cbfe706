# The Evrard (1988) collapse: a cold sphere, rho = M / (2 pi R^2 r), u = 0.05 G M / R, falls in
# under its own gravity and bounces; total energy (kinetic + thermal + potential) is the test.
scene: evrard
dim: 3
effects: [pressure, self_gravity, viscosity_switch, energy, variable_h]
particles:
  n: 10000
star:
  mass: 1.0
  radius: 1.0
eos:
  kind: ideal_gas
  gamma: 1.6666666666666667
gravity:
  G: 1.0
  opening_angle: 0.5
  method: tree
kernel:
  kind: wendland_c4
  h: auto
time:
  t_end: 3.0
  dt: auto
output:
  dir: output/evrard
  every: 0.5
