"""Adaptive smoothing length: h_i = eta (m_i/rho_i)^(1/d) per particle, solved with rho_i.

Springel & Hernquist (2002), Price (2012, sec. 2.4-2.5): per particle, Newton-Raphson on
f(h) = rho(h) - m_i (eta/h)^d (`newton_update`, a plain jitted function with its own tests), each
iteration one pass over the particle's candidates; the forces carry the grad-h factor Omega_i.

Neighbours come from a kd-tree whose nodes carry their largest allowed h (sphsim/engine/neighbours/
tree.py), so a particle's candidates follow its own h, not the scene's largest; from the tree's
leaf candidates each particle gets its own list (sphsim/engine/neighbours/lists.py) of the j within
support * max(limit_i, limit_j) + slack_i + slack_j (limit: the largest h it serves; slack: how
far the particle may move, half SKIN of its support or MOTION_STEPS steps at its speed, at
most SLACK_CAP of its support), and the
lists are kept from step to step (Verlet's idea) while every particle stays within its slack of
where they were cut and its h within its limit. Settled 2D star (N = 1600, 1 thread): the step
1.62 -> 0.64 ms, candidates 84 -> 22 per particle in every pass and a tree every 25-50 steps;
random cloud (N = 2e4, 2 threads): a tree every 2.4 steps. Each
evaluation starts from h predicted by the continuity equation, dh/dt = -(h/(d rho)) drho/dt
(computed in the force pass), and solves only the particles that need it: a particle whose h
wants more room than its list serves is solved again, alone, with its limit grown 1.25x.

The prediction is second order: h + dt dh/dt + dt^2/2 d2h/dt2, d2h/dt2 from the last two
evaluations' dh/dt, and it starts from where the last solve's final Newton step pointed (that
solve stopped once the step was below the tolerance; its h and rho, consistent with each other,
are the state's). On the settled 2D star (N = 1600, dt = 0.005, tolerance 1e-6) the first pass's
Newton step was 5e-6 (median; 1.5e-5 at the 90th percentile) with first-order prediction and
1e-4 without: 1.87 passes per particle, against 1.39 with both (measured). All three arrays are
carried in snapshots, so a resumed run predicts what the uninterrupted one did.
"""
from math import inf
from time import perf_counter
from typing import NamedTuple

import numpy as np

from sphsim.engine.jit import jit, jit_term
from sphsim.engine.neighbours import wrap_positions
from sphsim.engine.neighbours.lists import neighbour_lists
from sphsim.engine.neighbours.tree import build_tree, candidate_ranges, node_limits
from sphsim.engine.physics import variable_h
from sphsim.engine.scheme import BLOCK, ListTraversal
from sphsim.engine.smoothing import Reorder

# Lists serve 1.05x each particle's predicted h: room for h to settle within an evaluation; a
# particle that needs more gets its limit grown 1.25x, the lists cut again, and is solved again.
SEARCH_MARGIN = 1.05
GROWTH = 1.25
# Each particle may move 0.5 * support * SKIN * limit from where the lists were cut, or
# MOTION_STEPS steps at its speed where that is further, up to SLACK_CAP * support * limit
# (Smoothing._build; without the cap a 2e5-particle collapse asked for 112 GiB of lists).
SKIN = 0.05
MOTION_STEPS = 3
SLACK_CAP = 0.1
GROWTH_STEPS = 4

# Memory beyond the state, per particle (sphsim.run.simulation.check_memory): each particle's
# neighbour list (4 bytes an entry) and where it was cut. Measured 1007 against 635 bytes a
# particle of peak RSS in 2D at N = 1e6 (whole process, collapse scene, 3 steps); 1D and 3D
# scaled by their list lengths (~12 and ~130 entries against ~30).
EXTRA_BYTES = {1: 200, 2: 400, 3: 1000}

OMEGA = " * S.omega[i]"
# The pair loops read per-particle lists cut from the tree's leaf candidates (neighbours/lists.py).
TRAVERSAL = ListTraversal

# status codes of the solve, per particle
CONVERGED, AT_LIMIT, NOT_CONVERGED, AT_H_MIN = 0, 1, 2, 3


@jit_term
def newton_update(h, lo, up, rho, drho_dh, rho_h, dim, tolerance, h_min, h_limit):
    """One safeguarded Newton-Raphson step on f(h) = rho(h) - rho_h, rho_h = m (eta/h)^d.

    f < 0 at small h (the self term alone is below the target) and > 0 at large h, so every
    evaluation narrows the bracket [lo, up] around the root; a Newton step that leaves it bisects
    instead (or, with the bracket still open above, takes the fixed-point step eta (m/rho)^(1/d)
    within [h/2, 2h]). The bracket matters where a kernel's cut makes rho(h) jump (the truncated
    Gaussian): Newton alone cycles there. Returns (next h, lo, up, status): status -1 to go on,
    else CONVERGED (rho at this h stands), AT_LIMIT (wants h above h_limit) or AT_H_MIN."""
    f = rho - rho_h
    if f < 0.0:
        lo = h
    else:
        up = h
    df = drho_dh + dim * rho_h / h
    h_new = h - f / df if df != 0.0 else -1.0
    if not (lo < h_new < up):
        if up < inf:
            h_new = 0.5 * (lo + up) if lo > 0.0 else 0.5 * up
        else:
            h_new = min(max(h * (rho_h / rho) ** (1.0 / dim), 0.5 * h), 2.0 * h)
    status = -1
    if abs(h_new - h) <= tolerance * h or up - lo <= tolerance * h:
        status = CONVERGED
    elif h_new > h_limit and h >= h_limit:
        status = AT_LIMIT
    elif h_new < h_min and h <= h_min:
        status = AT_H_MIN
    return min(max(h_new, h_min), h_limit), lo, up, status


def density_source(dim, traversal):
    # A list holds some j outside i's support (it serves the larger h of each pair, with room to
    # move and grow), where the kernel is 0: evaluated anyway, with no test on r^2 first (with
    # the tree's leaf candidates that measured 1.5x faster on the settled 2D star).
    body = (f"q = sqrt(r2) * hinv\n"
            f"w, g = kernel(q)\n"
            f"acc += m[j] * w\n"
            f"dacc += m[j] * ({dim}.0 * w + q * q * g)")
    hd = " * ".join(["hinv"] * dim)
    args = (f"S, {traversal.ARGS}, todo, hlim, sigma, eta, tolerance, max_iterations, h_min, omega_floor, "
            "status, iterations, h_next_out")
    return f'''
@jit_term
def density_rows(lo, hi, {args}):
    """h_i, rho_i = sum_j m_j W(|x_i - x_j|, h_i) and Omega_i for the particles todo[lo:hi]."""
    x = S.x
    m = S.m
    rho = S.rho
    hh = S.h
    omega = S.omega
    eta_d = {" * ".join(["eta"] * dim)}
    for t in range(lo, hi):
        i = todo[t]
        h_limit = hlim[i]
{traversal.xi(8)}
        hi = min(max(hh[i], h_min), h_limit)
        lo = 0.0
        up = inf
        flag = {NOT_CONVERGED}
        h_next = hi
        rho_i = 0.0
        drho_dh = 0.0
        it = 0
        while it < max_iterations:
            it += 1
            hinv = 1.0 / hi
            acc = 0.0
            dacc = 0.0
{traversal.pairs(body, 12)}
            hd = {hd}
            rho_i = sigma * hd * acc
            drho_dh = -sigma * hd * hinv * dacc
            h_next, lo, up, step = newton_update(hi, lo, up, rho_i, drho_dh, m[i] * eta_d * hd, {dim}.0,
                                                 tolerance, h_min, h_limit)
            if step >= 0:
                flag = step
                break
            hi = h_next
        rho[i] = rho_i
        hh[i] = hi
        om = 1.0 + hi * drho_dh / ({dim}.0 * rho_i)
        omega[i] = om if om > omega_floor else omega_floor
        status[i] = flag
        h_next_out[i] = h_next
        iterations[i] += it


@jit(parallel=True)
def density({args}):
    """density_rows over blocks of {BLOCK} particles of todo: both twins (sphsim.engine.jit.Twins) then
    run the same machine code for the pair sums, so one and two threads agree bitwise."""
    n = todo.shape[0]
    for b in prange((n + {BLOCK} - 1) // {BLOCK}):
        density_rows(b * {BLOCK}, min(n, (b + 1) * {BLOCK}), {args})
'''


def pair_source(dim):
    """Both kernels of the pair, W(r, h_i) and W(r, h_j), for the pairs inside either support;
    and drho_i/dt = (1/Omega_i) sum_j m_j v_ij . grad_i W(r_ij, h_i) for the next h prediction."""
    hd = " * ".join(["hinv"] * dim)
    hjd = " * ".join(["hjinv"] * dim)
    dv = " + ".join(f"(vi{k} - v[{k}, j]) * dx{k}" for k in range(dim))
    per_i = "\n".join([f"vi{k} = v[{k}, i]" for k in range(dim)] + [
        "hi = hh[i]", "hi2 = hi * hi", "hinv = 1.0 / hi", f"wnorm = sigma * {hd}", "gnorm = wnorm * hinv * hinv",
        "drho = 0.0"])
    body = "\n".join([
        "rij = sqrt(r2)", "w, g = {kernel}(rij * hinv)", "w *= wnorm", "Fi = gnorm * g", "hjinv = 1.0 / hh[j]",
        "wj, gj = {kernel}(rij * hjinv)", f"Fj = sigma * {hjd} * hjinv * hjinv * gj",
        "h = 0.5 * (hi + hh[j])", f"drho += m[j] * Fi * ({dv})"])
    return dict(args="sigma, support, dhdt", setup="hh = S.h\nv = S.v\nm = S.m\nrho = S.rho\nomega = S.omega\nsupport2 = support * support",
                per_i=per_i, guard="r2 < support2 * max(hi2, hh[j] * hh[j])", body=body, gradients="Fi, Fj",
                corrected_w=("w", f"sigma * {hjd} * wj"),
                finish=f"dhdt[i] = -hi * drho / ({dim}.0 * rho[i] * omega[i])",
                no_pairs="dhdt[i] = 0.0")


class Smoothing:
    def __init__(self, scene, derived, kernel_module):
        self.dim = scene.dim
        self.support = kernel_module.SUPPORT
        self.sigma = kernel_module.SIGMA[scene.dim - 1]
        self.params = variable_h.params(scene, derived)
        self.report = None
        self.reorder = Reorder()
        self.timings = dict(neighbours=0.0, density=0.0)
        # Of the last evaluation's state, in its order: dh/dt (the force pass writes it), d2h/dt2
        # (from the dh/dt before, once asked for: _curvature) and the h its last Newton step gave.
        self.dhdt = None
        self.d2hdt2 = None
        self.h_next = None
        self.rate_before = None   # the dh/dt before, in the last state's order, dt_before after it
        self.dt_before = None
        # totals, for benchmarks: builds counts the evaluations that cut the lists afresh
        self.iterations = dict(evaluations=0, particles=0, passes=0, builds=0)
        # The order of the h prediction: 2 (the default, module docstring), 1 (h + dt dh/dt from
        # the evaluated h: how it was before) or 0 (start from the last h): for measurements.
        self.predict = 2
        self.anchor = None   # where the neighbour lists were cut (Anchor), in the state's order
        self.lists = None
        self._tree = None
        self.last_order = None
        self.box = getattr(derived, "box", None)   # periodic box or None
        self._period = np.zeros(3) if self.box is None else self.box.period

    def carried(self):
        """What the next step reads: its h prediction's inputs and where the kept lists were cut
        (in the last state's order)."""
        if self.dhdt is None:
            return {}
        carried = {"dhdt": self.dhdt, "h_next": self.h_next, "list_x": self.anchor.x,
                   "list_limit": self.anchor.limit, "list_slack": self.anchor.slack}
        if self._curvature() is not None:
            carried["d2hdt2"] = self.d2hdt2
        return carried

    def restore(self, carried):
        for name in ("dhdt", "d2hdt2", "h_next"):
            if name in carried:
                setattr(self, name, np.array(carried[name], dtype=np.float64))
        if all(name in carried for name in ("list_x", "list_limit", "list_slack")):
            self.anchor = Anchor(*[np.array(carried[name], dtype=np.float64)
                                   for name in ("list_x", "list_limit", "list_slack")])

    def _curvature(self):
        """d2h/dt2 of the last evaluation, from its dh/dt and the one before (None before two)."""
        if self.d2hdt2 is None and self.rate_before is not None and self.dt_before:
            self.d2hdt2 = (self.dhdt - self.rate_before) / self.dt_before
        return self.d2hdt2

    def _predicted(self, h, dt):
        """The h each particle's solve starts from, dt after the last evaluation; None where
        there is nothing to predict from (a first evaluation, a state of another size)."""
        fits = lambda a: a is not None and a.size == h.size
        if not (self.predict and dt is not None and fits(self.dhdt)):
            return None
        if self.predict == 1:
            return h + dt * self.dhdt
        start = self.h_next if fits(self.h_next) else h
        first = dt * self.dhdt
        curvature = self._curvature()
        if not fits(curvature):
            return start + first
        # d2h/dt2 from two dh/dt a short step apart (a step cut to land on an output time) is
        # noisy: its term never exceeds the first-order one, so a poor guess costs a pass or two
        # but never a search sized for a wild h.
        reach = np.abs(first)
        return start + first + np.clip((0.5 * dt * dt) * curvature, -reach, reach)

    def density(self, module, S, overwritten, dt=None):
        p = self.params
        t0 = perf_counter()
        predicted = self._predicted(S.h, dt)
        if predicted is not None:   # S is then the integrator's own state, whose h this writes
            S.h[:] = np.clip(predicted, p.h_min, p.h_max)
        fits = self.dhdt is not None and self.dhdt.size == S.h.size
        S, order, fresh = self._neighbours(S, overwritten, dt)
        n = S.m.size
        todo = np.arange(n)
        status = np.zeros(n, dtype=np.int8)
        iterations = np.zeros(n, dtype=np.int64)
        h_next = np.empty(n)   # every particle is in the first pass's todo
        t_density = 0.0
        while True:
            t1 = perf_counter()
            module.density(S, *self._geometry(), todo, self.anchor.limit, self.sigma, p.eta, p.tolerance,
                           p.max_iterations, p.h_min, variable_h.OMEGA_FLOOR, status, iterations, h_next)
            t_density += perf_counter() - t1
            todo = todo[(status[todo] == AT_LIMIT) & (self.anchor.limit[todo] < p.h_max)]
            if not todo.size:
                break
            if fresh:   # h wants more room than its list: grow it, and cut the lists again
                limit = self.anchor.limit
                limit[todo] = np.minimum(limit[todo] * GROWTH, p.h_max)
                self.lists = self._lists(self._tree, S.x, limit, self.anchor.slack)
            else:       # lists from an earlier step: built afresh, and everyone solved again
                S, again, fresh = self._build(S, overwritten, dt)
                order = again if order is None else order[again]
                iterations = iterations[again]
                todo = np.arange(n)
        self.timings["neighbours"] += perf_counter() - t0 - t_density
        self.timings["density"] += t_density
        self.iterations["evaluations"] += 1
        self.iterations["particles"] += n
        self.iterations["passes"] += int(iterations.sum())
        self.report = variable_h.report(status, S.ids, p)
        self.rate_before = (self.dhdt if order is None else self.dhdt[order]) if fits else None
        self.dt_before = dt if fits else None
        self.d2hdt2 = None
        self.dhdt = np.zeros(n)
        self.h_next = h_next
        self.last_order = order
        return S, (*self._geometry(), self.sigma, self.support, self.dhdt)

    def _neighbours(self, S, overwritten, dt):
        """(S, the order it was put in or None, whether the lists were built from S.x now).

        The lists are kept from step to step while every particle stays within its slack of
        where they were cut and every h within its limit. A state from elsewhere of the same
        particles (a resumed run's snapshot, with the anchor its run carried) gets the lists
        that run had: the tree over the anchor positions gives them (and the order the state is
        in already), so the resumed run is bitwise the uninterrupted one."""
        a = self.anchor
        if a is not None and a.x.shape == S.x.shape and _within(S.x, S.h, a.x, a.limit, a.slack, self._period):
            if S is self.reorder.last:
                self._wrap(S)
                return S, None, False
            tree = build_tree(a.x, self.dim, S.ids)
            if np.array_equal(tree.order, np.arange(S.m.size)):
                S = self.reorder(S, tree.order, overwritten)   # into buffers of its own
                self._wrap(S)
                self.lists = self._lists(tree, a.x, a.limit, a.slack)
                return S, None, False
        return self._build(S, overwritten, dt)

    def _geometry(self):
        """The lists, and the box's sides in a periodic scene, as the drivers take them."""
        return (*self.lists, self.box.period) if self.box is not None else self.lists

    def _wrap(self, S):
        """S's positions (its arrays the re-ordering's own) folded back into a periodic box:
        kept lists still serve, since every separation is a minimum image."""
        if self.box is not None:
            wrap_positions(S.x, self.box)

    def _build(self, S, overwritten, dt):
        """Tree and lists from the positions now: S in tree order."""
        p = self.params
        x = S.x
        if self.box is not None:   # the tree's boxes need the positions in the periodic box
            x = S.x.copy()
            wrap_positions(x, self.box)
        tree = build_tree(x, self.dim, S.ids)
        growing = self.dhdt is not None and self.dhdt.size == S.h.size and dt
        S = self.reorder(S, tree.order, overwritten)
        self._wrap(S)
        # never below h_min: a particle whose h is 0 (a state made by hand) still sees itself
        # and can grow
        h = np.maximum(S.h, p.h_min)
        limit = h * SEARCH_MARGIN
        if growing:   # room for GROWTH_STEPS more steps of a growing h
            limit = np.maximum(limit, h + (GROWTH_STEPS * dt) * self.dhdt[tree.order])
        limit = np.minimum(limit, p.h_max)
        # How far each particle may move before the lists are cut again: half SKIN of its
        # limit's support, or MOTION_STEPS steps at its speed where that is further (random cloud: a
        # tree every 1.9 steps with SKIN alone at 0.1, every 2.4 with both; SKIN 0.05 then
        # gives shorter lists at no more trees: 2.14 -> 1.32-1.41 x fixed h per step)
        slack = (0.5 * SKIN * self.support) * limit
        if dt:   # at most SLACK_CAP of the support: a fast particle must not list half the star
            speed = np.sqrt(np.einsum("ki,ki->i", S.v, S.v))
            slack = np.maximum(slack, np.minimum((MOTION_STEPS * dt) * speed, (SLACK_CAP * self.support) * limit))
        self.anchor = Anchor(x=S.x.copy(), limit=limit, slack=slack)
        self._tree = tree
        self.lists = self._lists(tree, S.x, limit, slack)
        self.iterations["builds"] += 1
        return S, tree.order, True

    def _lists(self, tree, x, limit, slack):
        """Each particle's j within support * max(limit_i, limit_j) + slack_i + slack_j: every
        pair inside a support while each particle moves less than its slack and h stays within
        its limit (r_ij then changed by at most slack_i + slack_j)."""
        ranges = candidate_ranges(tree, node_limits(tree, limit), self.support, dim=self.dim,
                                  slack=node_limits(tree, slack), period=self._period)
        return neighbour_lists(ranges, x, self.support * limit, slack, self.dim, self._period)


class Anchor(NamedTuple):
    """Where the neighbour lists were cut (positions, in the state's order), each particle's
    largest h they serve and how far it may move before they are cut again."""
    x: np.ndarray       # (3, N)
    limit: np.ndarray   # (N,)
    slack: np.ndarray   # (N,)


@jit
def _within(x, h, anchor_x, limit, slack, period):
    """Whether every particle is within its slack of its anchor and h within its limit (how far
    it moved: the minimum image along a periodic axis, where it may have been folded back)."""
    for i in range(x.shape[1]):
        d2 = 0.0
        for k in range(3):
            d = x[k, i] - anchor_x[k, i]
            if period[k] > 0.0:
                d -= period[k] * np.floor(d / period[k] + 0.5)
            d2 += d * d
        if not (d2 <= slack[i] * slack[i] and h[i] <= limit[i]):
            return False
    return True

