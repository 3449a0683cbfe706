"""Obviously-correct O(N^2) NumPy references for the jitted loops."""
import numpy as np

from sphsim.engine import kernels


def pair_geometry(x, dim, period=None):
    """dx[k, i, j] = x_i - x_j and r[i, j] for all pairs; with `period` (a box's side per axis,
    0 on an open one) dx is the nearest image of x_j."""
    dx = x[:dim, :, None] - x[:dim, None, :]
    for k in range(dim):
        if period is not None and period[k] > 0:
            dx[k] -= period[k] * np.round(dx[k] / period[k])
    return dx, np.sqrt((dx**2).sum(axis=0))


def kernel_values(name, dim, r, h):
    """W(r, h) and F = (dW/dr)/r on an array of distances, via the scalar kernel."""
    module = kernels.kernel_module(name)
    f = np.vectorize(lambda q: kernels.kernel_function(name, dim)(q)[0])(r / h)
    g = np.vectorize(lambda q: kernels.kernel_function(name, dim)(q)[1])(r / h)
    sigma = module.SIGMA[dim - 1]
    return sigma * f / h**dim, sigma * g / h ** (dim + 2)


def density(x, m, h, name, dim, period=None):
    """rho_i = sum_j m_j W(|x_i - x_j|, h)."""
    _, r = pair_geometry(x, dim, period)
    w, _ = kernel_values(name, dim, r, h)
    return w @ m


def pressure_acceleration(x, m, rho, P, h, name, dim, period=None):
    """-sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij as a (3, N) array."""
    dx, r = pair_geometry(x, dim, period)
    _, F = kernel_values(name, dim, r, h)
    coef = m[None, :] * (P / rho**2)[:, None] + m[None, :] * (P / rho**2)[None, :]
    acc = np.zeros_like(x)
    acc[:dim] = -(coef * F * dx).sum(axis=2)
    return acc


def viscosity_terms(x, v, m, rho, cs, h, name, dim, alpha, beta, period=None):
    """Monaghan (1992) viscosity: (dv/dt (3, N), du/dt (N,)) summed over approaching pairs."""
    dx, r = pair_geometry(x, dim, period)
    _, F = kernel_values(name, dim, r, h)
    dv = v[:dim, :, None] - v[:dim, None, :]
    vr = (dv * dx).sum(axis=0)
    mu = h * vr / (r**2 + 0.01 * h * h)
    c_ij = 0.5 * (cs[:, None] + cs[None, :])
    rho_ij = 0.5 * (rho[:, None] + rho[None, :])
    pi = np.where(vr < 0, (-alpha * c_ij * mu + beta * mu**2) / rho_ij, 0.0)
    acc = np.zeros_like(x)
    acc[:dim] = -(m[None, :] * pi * F * dx).sum(axis=2)
    return acc, 0.5 * (m[None, :] * pi * vr * F).sum(axis=1)


def energy_rate(x, v, m, rho, P, h, name, dim):
    """du_i/dt = (P_i/rho_i^2) sum_j m_j v_ij . grad_i W_ij."""
    dx, r = pair_geometry(x, dim)
    _, F = kernel_values(name, dim, r, h)
    vr = ((v[:dim, :, None] - v[:dim, None, :]) * dx).sum(axis=0)
    return P / rho**2 * (m[None, :] * vr * F).sum(axis=1)


def smoothing_lengths(x, m, eta, name, dim, period=None):
    """h_i solving sum_j m_j W(r_ij, h_i) = m_i (eta/h_i)^d, by bracketed root finding per particle."""
    from scipy.optimize import brentq

    _, r = pair_geometry(x, dim, period)
    sigma = kernels.kernel_module(name).SIGMA[dim - 1]
    f = np.vectorize(lambda q: kernels.kernel_function(name, dim)(q)[0])

    def mismatch(h, i):
        return (m * sigma * f(r[i] / h)).sum() / h**dim - m[i] * (eta / h) ** dim

    h = np.empty(m.size)
    for i in range(m.size):
        lo, hi = 1e-6, 1.0   # below every neighbour distance only the self term counts: f < 0
        while mismatch(hi, i) < 0:
            hi *= 2
        h[i] = brentq(mismatch, lo, hi, args=(i,), xtol=1e-14, rtol=1e-13)
    return h


def density_at(x, m, h, name, dim):
    """rho_i = sum_j m_j W(r_ij, h_i) for per-particle h, and Omega_i from a central difference."""
    _, r = pair_geometry(x, dim)
    rho = lambda hh: (kernel_values(name, dim, r, hh[:, None])[0] * m[None, :]).sum(axis=1)
    eps = 1e-6 * h
    drho_dh = (rho(h + eps) - rho(h - eps)) / (2 * eps)
    return rho(h), 1.0 + h * drho_dh / (dim * rho(h))


def grad_h_terms(x, v, m, rho, P, omega, cs, h, name, dim, alpha, beta):
    """Price (2012) grad-h pressure force and energy rate plus viscosity with pair-mean h and
    gradient: (dv/dt (3, N), du/dt (N,))."""
    dx, r = pair_geometry(x, dim)
    _, F_i = kernel_values(name, dim, r, h[:, None])   # grad W(r_ij, h_i)
    _, F_j = kernel_values(name, dim, r, h[None, :])   # grad W(r_ij, h_j)
    q = P / (omega * rho**2)
    coef = m[None, :] * (q[:, None] * F_i + q[None, :] * F_j)
    dv = v[:dim, :, None] - v[:dim, None, :]
    vr = (dv * dx).sum(axis=0)
    h_ij = 0.5 * (h[:, None] + h[None, :])
    mu = h_ij * vr / (r**2 + 0.01 * h_ij**2)
    c_ij = 0.5 * (cs[:, None] + cs[None, :])
    rho_ij = 0.5 * (rho[:, None] + rho[None, :])
    pi = np.where(vr < 0, (-alpha * c_ij * mu + beta * mu**2) / rho_ij, 0.0)
    F_mean = 0.5 * (F_i + F_j)
    acc = np.zeros_like(x)
    acc[:dim] = -((coef + m[None, :] * pi * F_mean) * dx).sum(axis=2)
    dudt = q * (m[None, :] * vr * F_i).sum(axis=1) + 0.5 * (m[None, :] * pi * vr * F_mean).sum(axis=1)
    return acc, dudt


def iad_matrices(x, m, rho, h, name, dim, period=None):
    """C_i = (sum_j (m_j/rho_j) (x_j - x_i)(x_j - x_i)^T W(r_ij, h_i))^-1 as an (N, dim, dim) array
    (Garcia-Senz, Cabezon & Escartin 2012)."""
    dx, r = pair_geometry(x, dim, period)
    C = np.empty((x.shape[1], dim, dim))
    for i in range(x.shape[1]):
        w, _ = kernel_values(name, dim, r[i], h[i])
        C[i] = np.linalg.inv(np.einsum("j,aj,bj->ab", m / rho * w, dx[:, i], dx[:, i]))
    return C


def iad_gradients(x, m, rho, h, name, dim, period=None):
    """G[:, i, j] = C_i (x_j - x_i) W(r_ij, h_i), the corrected gradient of W(h_i) at i."""
    dx, r = pair_geometry(x, dim, period)
    C = iad_matrices(x, m, rho, h, name, dim, period)
    G = np.empty_like(dx)
    for i in range(x.shape[1]):
        w, _ = kernel_values(name, dim, r[i], h[i])
        G[:, i] = -(C[i] @ dx[:, i]) * w
    return G


def iad_terms(x, v, m, rho, P, cs, h, name, dim, alpha, beta, period=None):
    """Rosswog's (2015) IAD0 pressure force and energy rate, with Monaghan viscosity on the mean
    corrected gradient: (dv/dt (3, N), du/dt (N,)). G_j of pair (i, j) is -G[:, j, i]."""
    dx, r = pair_geometry(x, dim, period)
    G_i = iad_gradients(x, m, rho, h, name, dim, period)
    G_j = -G_i.transpose(0, 2, 1)
    q = P / rho**2
    dv = v[:dim, :, None] - v[:dim, None, :]
    vr = (dv * dx).sum(axis=0)
    h_ij = 0.5 * (h[:, None] + h[None, :])
    mu = h_ij * vr / (r**2 + 0.01 * h_ij**2)
    pi = np.where(vr < 0, (-alpha * 0.5 * (cs[:, None] + cs[None, :]) * mu + beta * mu**2)
                  / (0.5 * (rho[:, None] + rho[None, :])), 0.0)
    G_mean = 0.5 * (G_i + G_j)
    acc = np.zeros_like(x)
    acc[:dim] = -(m * (q[:, None] * G_i + q[None, :] * G_j + pi * G_mean)).sum(axis=2)
    dudt = q * (m * (dv * G_i).sum(axis=0)).sum(axis=1) + 0.5 * (m * pi * (dv * G_mean).sum(axis=0)).sum(axis=1)
    return acc, dudt
