# Collision outcomes against approach speed and impact parameter (the lecture's stars at a
# quarter of the particles). Toy gravity binds everything, so the splash falls back later:
# ejected_mass is the mass that at some snapshot moved outwards with the energy to pass 1.5
# merged-star radii, remnant_mass the rest; remnant_radius (90% of the mass) is the star's size
# at t = 10.
scene: collide
set: {star1.n: 200, star2.n: 50, time.t_end: 10.0, output.every: 0.1}
vary:
  collision.speed: [1.0, 2.0, 4.0, 8.0]
  collision.impact_parameter: [0.0, 0.25, 0.5, 0.75]
record: [ejected_mass, remnant_mass, remnant_radius, profile_error, wall_s]
plot: {x: collision.speed, group: collision.impact_parameter}
