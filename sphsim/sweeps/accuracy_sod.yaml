# The price of accuracy, case 3: the Sod shock tube at t = 0.2, relative L1 density error
# (|x| < 0.5) against the exact Riemann solution. Neighbour counts are at the right (low) density.
scene: sod
set: {output.every: 0.2}
vary:
  - shock_tube.n_left: [100, 400, 1600, 6400]
    kernel.kind: [cubic_spline, wendland_c2]
    kernel.neighbours: [none]
  - {shock_tube.n_left: [100, 400, 1600, 6400], kernel.kind: wendland_c4, kernel.neighbours: auto}
  - {shock_tube.n_left: 1600, kernel.kind: wendland_c4, kernel.neighbours: [4, 6, 9, 14]}
  # A shock wants the fewest stable neighbours: the count sweep's best, 4, up to N_left = 9000.
  - {shock_tube.n_left: [3200, 6400, 9000], kernel.kind: wendland_c4, kernel.neighbours: 4}
  - {shock_tube.n_left: [400, 1600, 6400], kernel.kind: wendland_c4, kernel.neighbours: auto,
     effects: [[pressure, viscosity, energy, variable_h]]}
record: [sod_density_error, sod_velocity_error, sod_pressure_error, wall_s]
plot: {x: shock_tube.n_left, group: kernel.kind, pareto: sod_density_error}
