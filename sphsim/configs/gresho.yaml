# The Gresho-Chan vortex: a steady vortex held by its pressure in the periodic unit box. Exact at
# every time (the start), so L1 of v_phi at t = 1 is the scheme's error (sphsim verify --case gresho).
scene: gresho
dim: 2
effects: [pressure, viscosity_switch, energy]   # alpha per particle: decays in the shear
particles:
  per_side: 64                # particles along the box's side: the resolution
eos:
  kind: ideal_gas
  gamma: 1.6666666666666667
kernel:
  kind: wendland_c6
  h: auto
  h_factor: 1.6               # h = 1.6 x the kernel's eta x the spacing (82 neighbours)
  gradient: iad               # corrected gradients (IAD0): no zeroth-order error in the shear
viscosity_switch:
  alpha_max: 1.0
  alpha_min: 0.2              # a floor that damps the particles' noise ...
  velocity: reconstructed     # ... without braking the smooth flow (v_ij at the pairs' midpoints)
time:
  t_end: 1.0
  dt: auto
output:
  dir: output/gresho
  every: 0.25
