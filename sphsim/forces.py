"""Forces: density, equation of state and accelerations with exactly the scene's effects."""
from time import perf_counter

import numpy as np

from sphsim import kernels, physics
from sphsim.neighbours.cell_list import build_cells
from sphsim.particles import permute
from sphsim.scheme import load_scheme_module, term_effects

# Cells are a hair wider than the kernel support so that rounding in (x - x_min)/size can never
# put two particles closer than the support into non-adjacent cells.
_CELL_MARGIN = 1.0 + 1e-10
# Variable h: cells sized for 1.05x the largest h of the last step leave room for h to grow
# within a step (measured: 1.3x faster than 1.2x); a particle that needs more makes the cells
# grow 1.25x and the density pass rerun.
_SEARCH_MARGIN = 1.05


class Forces:
    """Callable: S -> (S re-ordered by cell with rho, P, u, cs, a, dudt, vsig filled in, order)."""

    def __init__(self, scene, derived):
        kmod = kernels.kernel_module(scene.kernel.kind)
        effects = [physics.effect_module(name) for name in term_effects(scene.effects)]
        self.needs_eos = any(mod.NEEDS_EOS for mod in effects)
        self.evolves_u = any(getattr(mod, "EVOLVES_U", False) for mod in effects)
        # energy.form: total: the integrator evolves e = v^2/2 + u, and S.dudt carries de/dt.
        self.evolves_e = self.evolves_u and scene.energy.form == "total"
        self._add_work = physics.effect_module("energy").add_work if self.evolves_e else None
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
        self.variable = "variable_h" in scene.effects
        if self.variable:
            self.smoothing = physics.effect_module("variable_h")   # imported only when named
            self.support, self.sigma = kmod.SUPPORT, sigma
            self.h_params = self.smoothing.params(scene, derived)
            self._overwritten += ("omega",)
        self.smoothing_report = None   # variable h: what went wrong in the last evaluation, if anything
        self._density = self._variable_density if self.variable else self._fixed_density

    def __call__(self, S):
        S, cells, geometry = self._density(S)
        t0 = perf_counter()
        if self.needs_eos:
            self.module.equation_of_state(S, self.eos_params)
        for n, prepare in self._prepares:
            self.params[n] = prepare(S, self.params[n])
        self.module.accelerations(S, *geometry, *self.params)
        if self.evolves_e:
            self._add_work(S)
        self.timings["force"] += perf_counter() - t0
        self.last_cells = cells
        return S, cells.order

    def _timed(self, phase, started):
        now = perf_counter()
        self.timings[phase] += now - started
        return now

    def _fixed_density(self, S):
        """Cells, re-ordering and rho at the scene's one h; the geometry the force loop takes."""
        t0 = perf_counter()
        cells = build_cells(S.x, self.dim, self.cut * _CELL_MARGIN)
        S = permute(S, cells.order, self._overwritten)
        t1 = self._timed("neighbours", t0)
        self.module.density(S, cells.cell_of, cells.rows, self.h, self.wnorm)
        self._timed("density", t1)
        return S, cells, (cells.cell_of, cells.rows, self.h, self.wnorm, self.gnorm)

    def _variable_density(self, S):
        """h_i, rho_i, Omega_i solved together; cells grown until every h fits (up to h_max).
        Returns the state, its cells and the geometry the force loop takes."""
        p = self.h_params
        h_search = min(p.h_max, _SEARCH_MARGIN * float(S.h.max()) if S.h.size else p.h_max)
        order = None
        while True:
            t0 = perf_counter()
            cells = build_cells(S.x, self.dim, self.support * h_search * _CELL_MARGIN)
            S = permute(S, cells.order, self._overwritten)
            order = cells.order if order is None else order[cells.order]
            status = np.empty(S.m.size, dtype=np.int8)
            t1 = self._timed("neighbours", t0)
            self.module.density(S, cells.cell_of, cells.rows, self.sigma, self.support, p.eta, p.tolerance,
                                p.max_iterations, p.h_min, h_search, self.smoothing.OMEGA_FLOOR, status)
            self._timed("density", t1)
            if h_search >= p.h_max or not (status == 1).any():
                break
            h_search = min(p.h_max, 1.25 * h_search)
        self.smoothing_report = self.smoothing.report(status, S.ids, p)
        cells = cells._replace(order=order)
        return S, cells, (cells.cell_of, cells.rows, self.sigma, self.support)

    def max_dt(self, factor):
        """The smallest step any effect's own timescale allows (inf if none has one)."""
        return min([dt(self.params[n], factor) for dt, n in self._max_dts], default=float("inf"))

    def potential_energy(self, S):
        return sum(energy(S, self.params[n]) for energy, n in self._potentials)
