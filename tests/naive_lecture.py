"""O(N^2) NumPy references for the lecture's operators and equations (sections 02-03)."""
import numpy as np

from naive import kernel_values, pair_geometry


_PAIRS = {}


def pairs(x, h, kernel, dim):
    """W_ij (N, N) and grad_i W_ij (3, N, N), every pair (kept for the last positions asked)."""
    key = (x.tobytes(), h, kernel, dim)
    if key not in _PAIRS:
        _PAIRS.clear()
        _PAIRS[key] = _pairs(x, h, kernel, dim)
    return _PAIRS[key]


def _pairs(x, h, kernel, dim):
    dx, r = pair_geometry(x, dim)
    w, F = kernel_values(kernel, dim, r, h)
    grad = np.zeros((3,) + r.shape)
    grad[:dim] = F * dx
    return w, grad


def estimate(x, m, rho, A, h, kernel, dim):
    """<A>_i = sum_j m_j/rho_j A_j W_ij."""
    w, _ = pairs(x, h, kernel, dim)
    return w @ (m / rho * A)


def gradient_direct(x, m, rho, A, h, kernel, dim):
    """sum_j m_j/rho_j A_j grad_i W_ij, (3, N)."""
    _, g = pairs(x, h, kernel, dim)
    return g @ (m / rho * A)


def divergence_direct(x, m, rho, A, h, kernel, dim):
    """sum_j m_j/rho_j A_j . grad_i W_ij for A (3, N)."""
    _, g = pairs(x, h, kernel, dim)
    return np.einsum("kij,kj->i", g, m / rho * A)


def curl_direct(x, m, rho, A, h, kernel, dim):
    """sum_j m_j/rho_j A_j x grad_i W_ij, (3, N)."""
    _, g = pairs(x, h, kernel, dim)
    VA = m / rho * A
    out = np.zeros_like(A)
    for k, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):
        out[k] = np.einsum("ij,j->i", g[b], VA[a]) - np.einsum("ij,j->i", g[a], VA[b])
    return out


def gradient_symmetric(x, m, rho, A, h, kernel, dim, form):
    """The lecture's three symmetric forms, written out pair by pair."""
    _, g = pairs(x, h, kernel, dim)
    if form == 1:      # (1/rho_i) sum_j m_j (A_j - A_i) grad_i W_ij
        c = m[None, :] * (A[None, :] - A[:, None]) / rho[:, None]
    elif form == 2:    # sum_j m_j/rho_j (A_j - A_i) grad_i W_ij
        c = (m / rho)[None, :] * (A[None, :] - A[:, None])
    else:              # rho_i sum_j m_j (A_j/rho_j^2 - A_i/rho_i^2) grad_i W_ij
        c = rho[:, None] * m[None, :] * ((A / rho**2)[None, :] - (A / rho**2)[:, None])
    return (g * c[None]).sum(axis=2)


def pressure_1977(x, m, rho, P, h, kernel, dim):
    """dv_i/dt = -(1/rho_i) sum_j m_j/rho_j P_j grad_i W_ij, (3, N)."""
    return -gradient_direct(x, m, rho, P, h, kernel, dim) / rho


def total_energy_rate(x, v, m, rho, P, h, kernel, dim):
    """de_i/dt = -sum_j m_j (P_i v_j/rho_i^2 + P_j v_i/rho_j^2) . grad_i W_ij."""
    _, g = pairs(x, h, kernel, dim)
    q = P / rho**2
    vj = np.einsum("kij,kj->ij", g, v)     # v_j . grad_i W_ij
    vi = np.einsum("kij,ki->ij", g, v)     # v_i . grad_i W_ij
    return -(m[None, :] * (q[:, None] * vj + q[None, :] * vi)).sum(axis=1)


def gradient_conservative(x, m, rho, A, h, kernel, dim):
    """rho_i sum_j m_j (A_j/rho_j^2 + A_i/rho_i^2) grad_i W_ij (the 1982 force's sign)."""
    _, g = pairs(x, h, kernel, dim)
    c = rho[:, None] * m[None, :] * ((A / rho**2)[None, :] + (A / rho**2)[:, None])
    return (g * c[None]).sum(axis=2)
