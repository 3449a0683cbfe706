"""Fixed smoothing length: the scene's one h for every particle (the lecture's choice).

The neighbour search is the cell list (cells of the kernel's support): with one h, a cell and
its 3^d neighbours hold exactly the candidates every particle of the cell needs.
"""
from time import perf_counter

from sphsim.engine.neighbours import wrap_positions
from sphsim.engine.neighbours.cell_list import build_cells, cell_ranges
from sphsim.engine.smoothing import Reorder

# Cells are a hair wider than the kernel support so that rounding in (x - x_min)/size can never
# put two particles closer than the support into non-adjacent cells.
CELL_MARGIN = 1.0 + 1e-10

OMEGA = ""
# Every pair loop evaluates the kernel for every candidate (no r^2 test): the generated module
# takes the kernel's branch-free form where it has one (sphsim.engine.kernels) as kernel_all, which the
# loops use where they vectorise (the density loop; the force loop without a signal speed).
EVERY_CANDIDATE = True


def density_source(dim, traversal):
    body = "w, g = kernel_all(sqrt(r2) * hinv)\nacc += m[j] * w"
    return f'''
@jit(parallel=True)
def density(S, {traversal.ARGS}, h, wnorm):
    """rho_i = sum_j m_j W(|x_i - x_j|, h), self term included (gather form)."""
    x = S.x
    m = S.m
    rho = S.rho
    hinv = 1.0 / h
    for i in prange(x.shape[1]):
{traversal.xi(8)}
        acc = 0.0
{traversal.pairs(body, 8)}
        rho[i] = wnorm * acc
'''


def pair_source(dim):
    return dict(args="h, wnorm, gnorm", setup="hinv = 1.0 / h", per_i="", guard=None,
                body="w, g = {kernel}(sqrt(r2) * hinv)\nw *= wnorm\nF = gnorm * g",
                gradients="F, F", finish="", corrected_w=("w", "w"))


class Smoothing:
    def __init__(self, scene, derived, kernel_module):
        sigma = kernel_module.SIGMA[scene.dim - 1]
        self.dim, self.h = scene.dim, derived.h
        self.cut = kernel_module.SUPPORT * derived.h
        self.wnorm = sigma / derived.h**scene.dim
        self.gnorm = sigma / derived.h ** (scene.dim + 2)
        self.report = None
        self.reorder = Reorder()
        self.timings = dict(neighbours=0.0, density=0.0)
        self.last_cells = None
        self.box = getattr(derived, "box", None)   # periodic box or None

    def carried(self):
        """Nothing beyond the state: one h for all, found from the scene."""
        return {}

    def restore(self, carried):
        pass

    def density(self, module, S, overwritten, dt=None):
        t0 = perf_counter()
        cells = build_cells(S.x, self.dim, self.cut * CELL_MARGIN, self.box)
        S = self.reorder(S, cells.order, overwritten)
        ranges = cell_ranges(cells)
        if self.box is not None:   # positions back in the box (the state's arrays are its own)
            wrap_positions(S.x, self.box)
            ranges = (*ranges, self.box.period)
        t1 = perf_counter()
        module.density(S, *ranges, self.h, self.wnorm)
        self.timings["neighbours"] += t1 - t0
        self.timings["density"] += perf_counter() - t1
        self.last_cells, self.last_order = cells, cells.order
        return S, (*ranges, self.h, self.wnorm, self.gnorm)
