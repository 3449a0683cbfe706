"""Forces: density, equation of state and accelerations with exactly the scene's effects."""
from time import perf_counter

from sphsim import kernels, physics
from sphsim.neighbours.cell_list import build_cells
from sphsim.particles import permute
from sphsim.scheme import load_scheme_module

# Cells are a hair wider than the kernel support so that rounding in (x - x_min)/size can never
# put two particles closer than the support into non-adjacent cells.
_CELL_MARGIN = 1.0 + 1e-10


class Forces:
    """Callable: S -> (S re-ordered by cell with rho, P, u, cs, a, dudt, vsig filled in, order)."""

    def __init__(self, scene, derived):
        kmod = kernels.kernel_module(scene.kernel.kind)
        effects = [physics.effect_module(name) for name in scene.effects]
        self.needs_eos = any(mod.NEEDS_EOS for mod in effects)
        self.evolves_u = any(getattr(mod, "EVOLVES_U", False) for mod in effects)
        eos_name = scene.eos.kind if self.needs_eos else None
        self.module = load_scheme_module(scene.kernel.kind, scene.dim, scene.effects, eos_name)
        self.params = [mod.params(scene, derived) for mod in effects]
        self._prepares = [(n, mod.prepare) for n, mod in enumerate(effects) if hasattr(mod, "prepare")]
        self._potentials = [(mod.potential_energy, n) for n, mod in enumerate(effects)
                            if hasattr(mod, "potential_energy")]
        self._max_dts = [(mod.max_dt, n) for n, mod in enumerate(effects) if hasattr(mod, "max_dt")]
        self.eos_params = physics.eos_module(eos_name).params(scene, derived) if eos_name else None
        self.dim, self.h = scene.dim, derived.h
        self.cut = kmod.SUPPORT * derived.h
        sigma = kmod.SIGMA[scene.dim - 1]
        self.wnorm = sigma / derived.h**scene.dim
        self.gnorm = sigma / derived.h ** (scene.dim + 2)
        self.timings = dict(neighbours=0.0, density=0.0, force=0.0)   # seconds, accumulated
        self._overwritten = ("rho", "a", "dudt", "vsig") + (("P", "P_rho2", "cs") if self.needs_eos else ())

    def __call__(self, S):
        t0 = perf_counter()
        cells = build_cells(S.x, self.dim, self.cut * _CELL_MARGIN)
        S = permute(S, cells.order, self._overwritten)
        geometry = (cells.cell_of, cells.rows, self.h)
        t1 = perf_counter()
        self.module.density(S, *geometry, self.wnorm)
        t2 = perf_counter()
        if self.needs_eos:
            self.module.equation_of_state(S, self.eos_params)
        for n, prepare in self._prepares:
            self.params[n] = prepare(S, self.params[n])
        self.module.accelerations(S, *geometry, self.wnorm, self.gnorm, *self.params)
        t3 = perf_counter()
        for phase, seconds in (("neighbours", t1 - t0), ("density", t2 - t1), ("force", t3 - t2)):
            self.timings[phase] += seconds
        self.last_cells = cells
        return S, cells.order

    def max_dt(self, factor):
        """The smallest step any effect's own timescale allows (inf if none has one)."""
        return min([dt(self.params[n], factor) for dt, n in self._max_dts], default=float("inf"))

    def potential_energy(self, S):
        return sum(energy(S, self.params[n]) for energy, n in self._potentials)
