# The lecture's Simulation 1: a random cloud of particles collapses into a toy star.
# Every key below is public interface (see README, "Config keys").
scene: toy_star
dim: 2                      # 1, 2 or 3: random placement in a segment, disc or ball
effects: [pressure, toy_gravity, damping]

particles:
  n: 100
  seed: 42

star:
  mass: 2.0                 # M
  radius: 0.75              # R

eos:
  kind: polytropic          # P = k rho^(1 + 1/n)
  k: 0.1
  n: 1.0

toy_gravity:
  lambda: auto              # from M, R, k, n and dim (2D, n = 1: 8kM/(pi R^4) = 1.6096)

damping:
  nu: 1.0

kernel:
  kind: truncated_gaussian  # exp(-q^2) cut at 3h, renormalised
  h: auto                   # (R/2)(K/N)^(1/dim), K = 11.38: in 2D = 0.04/sqrt(N/1000)

time:
  t_end: 20.0
  dt: 0.04

output:
  dir: output/collapse
  every: 1.0                # simulated time between snapshots
