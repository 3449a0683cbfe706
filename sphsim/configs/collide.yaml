# The lecture's Simulation 2: a soft head-on collision of two toy stars.
# `sphsim collide` runs this file; its options (--n1, --speed, ...) are --set shortcuts.
# The lecture fixes the stars, N = N1 + N2, h = 0.04/sqrt(N/1000) and m = (M1 + M2)/N;
# the choices marked "chosen" are ours (the table is silent on them).
scene: collision
dim: 2
effects: [pressure, mutual_gravity, viscosity, damping]

star1:
  n: 400
  mass: 4.0
  radius: 0.75
  seed: 1
  relaxed: ""               # path to a relaxed_star1.h5 to skip its relaxation
star2:
  n: 100
  mass: 1.0
  radius: 0.5
  seed: 2
  relaxed: ""

collision:
  separation: 1.5           # chosen: centres 1.5 apart, a gap of 0.25 between the surfaces
  speed: 0.5                # chosen: approach speed; toy gravity adds ~1.5 by contact (Mach ~1.5)
  impact_parameter: 0.0     # head on
  relax_time: 10.0          # each star relaxes alone for this long with damping relax_nu
  relax_nu: 1.0

eos:
  kind: polytropic          # chosen: the collapse's gas, k = 0.1, n = 1
  k: 0.1
  n: 1.0

toy_gravity:
  lambda: auto              # the lambda that holds star 1 at R1 (8kM1/(pi R1^4) = 3.219)

viscosity:
  alpha: 1.0                # Monaghan (1992)
  beta: 2.0

damping:
  nu: 0.3                   # chosen: slow enough to let the stars meet, so the remnant settles

kernel:
  kind: truncated_gaussian
  h: auto                   # 0.04/sqrt(N/1000), N = N1 + N2

time:
  t_end: 20.0
  dt: auto                  # Courant (cfl) and force criteria: the impact needs small steps
  cfl: 0.3
  force_factor: 0.25

output:
  dir: output/collide
  every: 0.1
