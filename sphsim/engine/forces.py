"""Forces: density, equation of state and accelerations with exactly the scene's effects."""
from time import perf_counter

import numpy as np

from sphsim.engine import kernels, physics
from sphsim.engine.scheme import load_scheme_module, term_effects, traversal
from sphsim.engine.smoothing import scheme_module


class Forces:
    """Callable: S -> S re-ordered for the neighbour search, with rho, P, u, cs, a, dudt, vsig
    (and, with adaptive smoothing, h and Omega) filled in.

    `follow` names arrays the caller keeps beside the state (the integrator's half-step
    velocities): they are re-ordered in place with it, so no caller ever sees the order.
    A state this returned becomes, once handed back, the buffer of a later result (see
    smoothing.Reorder): copy an evaluated state to keep it past the next evaluation."""

    def __init__(self, scene, derived):
        kmod = kernels.kernel_module(scene.kernel.kind)
        effects = [physics.effect_module(name) for name in term_effects(scene.effects)]
        self.needs_eos = any(mod.NEEDS_EOS for mod in effects)
        self.evolves_u = any(getattr(mod, "EVOLVES_U", False) for mod in effects)
        # energy.form: total: the integrator evolves e = v^2/2 + u, and S.dudt carries de/dt.
        self.evolves_e = self.evolves_u and scene.energy.form == "total"
        self._add_work = physics.effect_module("energy").add_work if self.evolves_e else None
        eos_name = scene.eos.kind if self.needs_eos else None
        self.box = getattr(derived, "box", None)   # a periodic box, or None
        periodic = self.box.axes if self.box is not None else ()
        # an effect whose config picks another pair function (term_name) under the corrected gradients
        names = {name: mod.term_name(scene) for name, mod in zip(term_effects(scene.effects), effects)
                 if hasattr(mod, "term_name") and scene.kernel.gradient == "iad"}
        self.module = load_scheme_module(scene.kernel.kind, scene.dim, scene.effects, eos_name, periodic,
                                         scene.kernel.gradient, {k: v for k, v in names.items() if v})
        self._corrected = scene.kernel.gradient == "iad"   # IAD matrices before the force pass
        self.params = [mod.params(scene, derived) for mod in effects]
        self._prepares = [(n, mod.prepare) for n, mod in enumerate(effects) if hasattr(mod, "prepare")]
        # terms that read div v and curl v (the viscosity switch): computed before the force pass
        self._gradients = [(n, mod) for n, mod in enumerate(effects) if getattr(mod, "GRADIENTS", False)]
        self._structure = len(traversal(scheme_module(scene.effects), scene.dim, periodic).ARGS.split(","))
        self._sigma = kmod.SIGMA[scene.dim - 1]
        # effects whose field the gravity seam computes (self-gravity): imported only where named
        self._fields = [(n, mod) for n, mod in enumerate(effects) if getattr(mod, "FIELD", False)]
        self._gravity = _gravity_field(scene) if self._fields else None
        self._potentials = [(mod.potential_energy, n) for n, mod in enumerate(effects)
                            if hasattr(mod, "potential_energy")]
        self._max_dts = [(mod.max_dt, n) for n, mod in enumerate(effects) if hasattr(mod, "max_dt")]
        self.eos_params = physics.eos_module(eos_name).params(scene, derived) if eos_name else None
        self.dim, self.h = scene.dim, derived.h
        self.cut = kmod.SUPPORT * derived.h
        self.smoothing = scheme_module(scene.effects).Smoothing(scene, derived, kmod)
        self.wnorm = kmod.SIGMA[scene.dim - 1] / derived.h**scene.dim   # fixed h's W(0) / m
        self.timings = dict(neighbours=0.0, density=0.0, force=0.0)   # seconds, accumulated
        if self._fields:
            self.timings["gravity"] = 0.0
        self._overwritten = ("rho", "a", "dudt", "vsig", "omega") + (("P", "P_rho2", "cs") if self.needs_eos else ())

    def __call__(self, S, dt=None, follow=()):
        """The evaluated state; dt (the step that led here) lets adaptive smoothing predict h."""
        before = dict(self.smoothing.timings)
        S, geometry = self.smoothing.density(self.module, S, self._overwritten, dt)
        for phase in before:
            self.timings[phase] += self.smoothing.timings[phase] - before[phase]
        if self._fields:   # timed apart (timings["gravity"])
            self._fill_fields(S)
        t0 = perf_counter()
        if self.needs_eos:
            self.module.equation_of_state(S, self.eos_params)
        for n, prepare in self._prepares:
            self.params[n] = prepare(S, self.params[n])
        if self._corrected:
            self.module.accelerations(S, *geometry, self._corrected_gradients(S, geometry, dt), *self.params)
        else:
            if self._gradients:
                self._update_gradient_terms(S, geometry, dt)
            self.module.accelerations(S, *geometry, *self.params)
        if self.evolves_e:
            self._add_work(S)
        self.timings["force"] += perf_counter() - t0
        order = self.smoothing.last_order   # None: the evaluation kept the order
        for arr in follow if order is not None else ():
            self.smoothing.reorder.follow(arr, order)
        return S

    def _fill_fields(self, S):
        t0 = perf_counter()
        field = self._gravity(S.x, S.m, S.h, S.ids)
        for n, mod in self._fields:
            self.params[n] = mod.fill(self.params[n], field, S)
        self.timings["gravity"] += perf_counter() - t0

    def _update_gradient_terms(self, S, geometry, dt):
        """div v and the size of curl v of every particle, handed to the terms that read them (update)."""
        n = S.m.size
        divv, curl = np.empty(n), np.empty(n)
        self.module.velocity_gradients(S, *geometry[:self._structure], self._sigma, divv, curl)
        self._hand_gradients(S, divv, curl, dt)

    def _corrected_gradients(self, S, geometry, dt):
        """Every particle's IAD matrix C (its upper triangle, one row per entry), and, for the
        terms that read them, div v and curl v from the same corrected gradients."""
        n = S.m.size
        C = np.empty((self.dim * (self.dim + 1) // 2, n))
        if not self._gradients:
            self.module.corrected_gradients(S, *geometry[:self._structure], self._sigma, C)
            return C
        divv, curl, gradv = np.empty(n), np.empty(n), np.zeros((9, n))
        self.module.corrected_gradients(S, *geometry[:self._structure], self._sigma, C, divv, curl, gradv)
        self._hand_gradients(S, divv, curl, dt, gradv)
        return C

    def _hand_gradients(self, S, divv, curl, dt, gradv=None):
        """Each term that reads the velocity gradients gets them (update); gradv, dv_a/dx_c in
        row 3a + c, only from the corrected pass."""
        for n_term, mod in self._gradients:
            extra = {} if gradv is None else {"gradv": gradv}
            self.params[n_term] = mod.update(S, self.params[n_term], divv, curl, dt, self.smoothing.last_order, **extra)

    def carried(self):
        """{name: array} the run carries beyond the state, in its order (the smoothing scheme's:
        adaptive h's dh/dt, from which the next step predicts h; the viscosity switch's alpha):
        stored in snapshots, so a resumed run is bitwise the uninterrupted one."""
        out = dict(self.smoothing.carried())
        for n, mod in self._gradients:
            out.update(mod.carried(self.params[n]))
        return out

    def restore(self, carried):
        """Take back what carried() gave, read from a snapshot (absent keys are left alone)."""
        self.smoothing.restore(carried)
        for n, mod in self._gradients:
            self.params[n] = mod.restore(self.params[n], carried)

    @property
    def smoothing_report(self):
        """What went wrong in the last h solve (adaptive smoothing), if anything; else None."""
        return self.smoothing.report

    @property
    def last_cells(self):
        """The fixed-h cell list of the last evaluation (None under adaptive smoothing)."""
        return getattr(self.smoothing, "last_cells", None)

    @property
    def h_params(self):
        return getattr(self.smoothing, "params", None)

    def max_dt(self, factor):
        """The smallest step any effect's own timescale allows (inf if none has one)."""
        return min([dt(self.params[n], factor) for dt, n in self._max_dts], default=float("inf"))

    def potential_energy(self, S):
        return sum(energy(S, self.params[n]) for energy, n in self._potentials)


def _gravity_field(scene):
    """The self-gravity field of the scene's gravity section (sphsim.engine.gravity)."""
    from sphsim.engine.gravity import Field

    cfg = scene.gravity
    return Field(scene.kernel.kind, cfg.G, cfg.opening_angle, cfg.method, cfg.multipole)
