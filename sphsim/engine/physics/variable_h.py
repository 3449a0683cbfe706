"""Variable smoothing length: h_i = eta (m_i/rho_i)^(1/d), solved together with rho_i.

Springel & Hernquist (2002), Price (2012, J. Comp. Phys. 231, 759, sec. 2.4-2.5). Each particle's
h_i and rho_i = sum_j m_j W(r_ij, h_i) are found by Newton-Raphson on
f(h) = rho(h) - m_i (eta/h)^d, and the forces carry the grad-h term
Omega_i = 1 + (h_i / (d rho_i)) sum_j m_j dW_ij/dh_i through P_i / (Omega_i rho_i^2), which keeps
momentum and energy conserved when h varies in space and time.

This is not a term but a smoothing scheme: its solver and loops are sphsim/engine/smoothing/adaptive.py
(SCHEME), which the generated drivers use when a scene names it, so a fixed-h scene compiles none
of it. This module is its configuration: parameters, the eta rule and the report.
"""
from typing import NamedTuple

STAGE = "smoothing"
NEEDS_EOS = False
SCHEME = "sphsim.engine.smoothing.adaptive"

# Omega_i falls towards 0 only for a particle with almost no neighbours (its density is all
# self-contribution); the floor keeps P/(Omega rho^2) finite for such a particle.
OMEGA_FLOOR = 0.1
class VariableHParams(NamedTuple):
    eta: float
    tolerance: float        # |dh| / h at which Newton-Raphson stops
    max_iterations: int
    h_min: float
    h_max: float


def resolve(scene, derived):
    """{eta, h_min, h_max} with 'auto' replaced: the scene layer's rule
    (sphsim.scene.resolution.variable_h_limits), handed in as derived.smoothing."""
    return dict(derived.smoothing)


def params(scene, derived):
    r = resolve(scene, derived)
    return VariableHParams(eta=r["eta"], tolerance=scene.variable_h.tolerance,
                           max_iterations=scene.variable_h.max_iterations,
                           h_min=min(r["h_min"], r["h_max"]), h_max=r["h_max"])


def sections(scene, derived):
    """Effects and config sections that carry variable h into a scene derived from this one
    (a relaxation), with every 'auto' resolved."""
    r = resolve(scene, derived)
    return ["variable_h"], {"variable_h": {**r, "tolerance": scene.variable_h.tolerance,
                                           "max_iterations": scene.variable_h.max_iterations}}


def report(status, ids, prm):
    """A one-line account of the particles whose h did not settle (status from the density
    pass), or None when all converged."""
    import numpy as np

    problems = []
    for code, what in ((1, f"reached variable_h.h_max = {prm.h_max:.4g} (too few neighbours)"),
                       (3, f"reached variable_h.h_min = {prm.h_min:.4g} (crowded together)"),
                       (2, f"did not converge in {prm.max_iterations} iterations")):
        hit = np.flatnonzero(status == code)
        if hit.size:
            problems.append(f"{hit.size} particle{'s' if hit.size > 1 else ''} {what}, e.g. ID {ids[hit[0]]}")
    return "variable_h: " + "; ".join(problems) if problems else None
