"""The lecture's kernel and particle approximations and its SPH operators (section 02).

For particles at x_j with masses m_j, densities rho_j and a field A_j:

  estimate        <A>_i = sum_j (m_j/rho_j) A_j W_ij
  direct forms    grad A_i = sum_j (m_j/rho_j) A_j grad_i W_ij, and with . (div) and x (curl)
  symmetric_1     grad A_i = (1/rho_i) sum_j m_j (A_j - A_i) grad_i W_ij
  symmetric_2     grad A_i = sum_j (m_j/rho_j) (A_j - A_i) grad_i W_ij
  symmetric_3     grad A_i = rho_i sum_j m_j (A_j/rho_j^2 - A_i/rho_i^2) grad_i W_ij

each exactly as the lecture writes it (symmetric_3 with its minus sign: the pressure force of
Gingold & Monaghan 1982 has a plus there, `conservative` below, which is what makes it antisymmetric).
Neighbour pairs come from the engine's cell list and the kernel from sphsim.engine.kernels, found once
(`neighbours`) and shared by every operator, which is a sum over pairs (np.bincount): the pairs
of a few 1e4 particles fit in memory, and the operators stay as short as the formulas.
"""
from typing import NamedTuple

import numpy as np

from sphsim.engine import kernels
from sphsim.engine.jit import jit, jit_term
from sphsim.engine.neighbours.cell_list import build_cells

GRADIENT_FORMS = ("direct", "symmetric_1", "symmetric_2", "symmetric_3", "conservative")
LABELS = {   # for figures (matplotlib mathtext)
    "direct": r"direct: $\sum_j (m_j/\rho_j) A_j \nabla_i W_{ij}$",
    "symmetric_1": r"symmetric_1: $(1/\rho_i) \sum_j m_j (A_j - A_i) \nabla_i W_{ij}$",
    "symmetric_2": r"symmetric_2: $\sum_j (m_j/\rho_j) (A_j - A_i) \nabla_i W_{ij}$",
    "symmetric_3": r"symmetric_3: $\rho_i \sum_j m_j (A_j/\rho_j^2 - A_i/\rho_i^2) \nabla_i W_{ij}$",
    "conservative": r"conservative: $\rho_i \sum_j m_j (A_j/\rho_j^2 + A_i/\rho_i^2) \nabla_i W_{ij}$",
}


class Neighbours(NamedTuple):
    """Every pair (i, j) with r_ij inside the kernel's support, self pairs included."""
    i: np.ndarray      # (P,) int64
    j: np.ndarray      # (P,) int64
    w: np.ndarray      # (P,) W(r_ij, h)
    grad: np.ndarray   # (3, P) grad_i W_ij = W'(r_ij) (x_i - x_j) / r_ij
    n: int             # particle count


def neighbours(x, dim, h, kernel):
    """The pairs of positions x (3, N) within the support of `kernel` (a sphsim.engine.kernels name)."""
    kmod = kernels.kernel_module(kernel)
    cut = kmod.SUPPORT * h
    cells = build_cells(x, dim, cut * (1.0 + 1e-10))
    xs = np.ascontiguousarray(x[:, cells.order])
    count = _count_pairs(xs, cells.cell_of, cells.rows, cut * cut)
    start = np.concatenate(([0], np.cumsum(count)))
    sigma = kmod.SIGMA[dim - 1]
    i, j, w, grad = _fill_pairs(xs, cells.cell_of, cells.rows, cut * cut, start,
                                kernels.kernel_function(kernel, dim), 1.0 / h, sigma / h**dim, sigma / h ** (dim + 2))
    return Neighbours(i=cells.order[i], j=cells.order[j], w=w, grad=grad, n=x.shape[1])


@jit
def _count_pairs(x, cell_of, rows, cut2):
    count = np.zeros(x.shape[1], dtype=np.int64)
    for i in range(x.shape[1]):
        c = cell_of[i]
        for r in range(rows.shape[1]):
            for j in range(rows[c, r, 0], rows[c, r, 1]):
                d0, d1, d2 = x[0, i] - x[0, j], x[1, i] - x[1, j], x[2, i] - x[2, j]
                if d0 * d0 + d1 * d1 + d2 * d2 < cut2:
                    count[i] += 1
    return count


@jit_term   # takes the kernel as an argument, which numba's disk cache cannot key on
def _fill_pairs(x, cell_of, rows, cut2, start, kernel, hinv, wnorm, gnorm):
    total = start[-1]
    # zeros: should rounding ever count a pair the fill does not take, its slot adds nothing
    pi, pj = np.zeros(total, dtype=np.int64), np.zeros(total, dtype=np.int64)
    w, grad = np.zeros(total), np.zeros((3, total))
    for i in range(x.shape[1]):
        p = start[i]
        c = cell_of[i]
        for r in range(rows.shape[1]):
            for j in range(rows[c, r, 0], rows[c, r, 1]):
                d0, d1, d2 = x[0, i] - x[0, j], x[1, i] - x[1, j], x[2, i] - x[2, j]
                r2 = d0 * d0 + d1 * d1 + d2 * d2
                if r2 < cut2 and p < start[i + 1]:
                    f, g = kernel(np.sqrt(r2) * hinv)
                    pi[p], pj[p], w[p] = i, j, wnorm * f
                    grad[0, p], grad[1, p], grad[2, p] = gnorm * g * d0, gnorm * g * d1, gnorm * g * d2
                    p += 1
    return pi, pj, w, grad


def _sum(nb, values):
    """sum over j of per-pair values (P,) or (k, P), for every i."""
    if values.ndim == 1:
        return np.bincount(nb.i, weights=values, minlength=nb.n)
    return np.array([np.bincount(nb.i, weights=v, minlength=nb.n) for v in values])


def density(nb, m):
    """rho_i = sum_j m_j W_ij."""
    return _sum(nb, m[nb.j] * nb.w)


def estimate(nb, m, rho, A):
    """<A>_i = sum_j (m_j/rho_j) A_j W_ij (the particle approximation at x_i)."""
    return _sum(nb, (m / rho * A)[nb.j] * nb.w)


def gradient(nb, m, rho, A, form="direct"):
    """grad A_i (3, N) of a scalar field A (N,) in one of GRADIENT_FORMS."""
    i, j = nb.i, nb.j
    if form == "direct":
        c = (m / rho * A)[j]
    elif form == "symmetric_1":
        c = m[j] * (A[j] - A[i]) / rho[i]
    elif form == "symmetric_2":
        c = (m / rho)[j] * (A[j] - A[i])
    elif form == "symmetric_3":
        c = rho[i] * m[j] * (A[j] / rho[j] ** 2 - A[i] / rho[i] ** 2)
    elif form == "conservative":
        c = rho[i] * m[j] * (A[j] / rho[j] ** 2 + A[i] / rho[i] ** 2)
    else:
        raise ValueError(f"unknown gradient form {form!r} (known: {', '.join(GRADIENT_FORMS)})")
    return _sum(nb, c * nb.grad)


def divergence(nb, m, rho, A):
    """div A_i = sum_j (m_j/rho_j) A_j . grad_i W_ij of a vector field A (3, N)."""
    VA = (m / rho * A)[:, nb.j]
    return _sum(nb, (VA * nb.grad).sum(axis=0))


def curl(nb, m, rho, A):
    """curl A_i (3, N) = sum_j (m_j/rho_j) A_j x grad_i W_ij of a vector field A (3, N)."""
    VA, g = (m / rho * A)[:, nb.j], nb.grad
    return _sum(nb, np.array([VA[1] * g[2] - VA[2] * g[1], VA[2] * g[0] - VA[0] * g[2],
                              VA[0] * g[1] - VA[1] * g[0]]))
