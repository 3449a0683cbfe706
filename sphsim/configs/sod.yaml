# The Sod (1978) shock tube: the energy equation and artificial viscosity against the exact
# Riemann solution (p* = 0.30313, u* = 0.92745 at t > 0).
scene: shock_tube
dim: 1
effects: [pressure, viscosity, energy]
shock_tube:
  rho_left: 1.0
  p_left: 1.0
  rho_right: 0.125
  p_right: 0.1
  n_left: 400               # particles in -1 < x < 0; the right side gets 1/8 as many per length
  half_width: 1.0
  h_factor: 1.2             # h = 1.2 x the right spacing
eos:
  kind: ideal_gas
  gamma: 1.4
kernel:
  kind: cubic_spline
  h: auto
viscosity:
  alpha: 1.0
  beta: 2.0
time:
  t_end: 0.2
  dt: auto
output:
  dir: output/sod
  every: 0.05
