# The price of accuracy, case 4: the Gresho-Chan vortex at t = 1, L1 of v_phi (r < 0.5) against the
# exact (steady) vortex. Standard SPH's zeroth-order pressure error and its viscosity both show.
scene: gresho
# Standard SPH, as these rows were measured (2026-12-20): the shipped config has since taken the
# corrected gradients and the reconstructed viscosity (docs/guide/hard-cases.md).
set: {output.every: 1.0, kernel.gradient: standard, viscosity_switch.velocity: pairwise,
      viscosity_switch.alpha_min: 0.0, kernel.h_factor: 1.3}
vary:
  # The shipped setting (viscosity switch, kernel.h_factor 1.3), two Wendland kernels.
  - particles.per_side: [16, 32, 64]
    kernel.kind: [wendland_c4, wendland_c6]
    kernel.neighbours: [none]
  # The neighbour count growing with N.
  - {particles.per_side: [16, 32, 64], kernel.kind: wendland_c4, kernel.neighbours: auto}
  # The neighbour axis at one N.
  - {particles.per_side: 32, kernel.kind: wendland_c4, kernel.neighbours: [20, 30, 45, 65]}
  # The switch off: constant alpha = 1 (Monaghan 1992).
  - {particles.per_side: [32, 64], kernel.kind: wendland_c4, kernel.neighbours: none,
     effects: [[pressure, viscosity, energy]]}
record: [gresho_l1, wall_s]
plot: {x: particles.per_side, group: kernel.kind, pareto: gresho_l1}
