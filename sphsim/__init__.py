"""sphsim: Smoothed Particle Hydrodynamics for the command line (toy stars, numba cell lists)."""
from sphsim.threads import set_wait_policy

__version__ = "0.1.0"

set_wait_policy()   # before anything can start numba's thread pool
