"""sphsim: Smoothed Particle Hydrodynamics for the command line (toy stars, numba cell lists)."""

__version__ = "0.1.0"
