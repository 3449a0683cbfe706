"""Obviously-correct O(N^2) NumPy references for the jitted loops."""
import numpy as np

from sphsim import kernels


def pair_geometry(x, dim):
    """dx[k, i, j] = x_i - x_j and r[i, j] for all pairs."""
    dx = x[:dim, :, None] - x[:dim, None, :]
    return dx, np.sqrt((dx**2).sum(axis=0))


def kernel_values(name, dim, r, h):
    """W(r, h) and F = (dW/dr)/r on an array of distances, via the scalar kernel."""
    module = kernels.kernel_module(name)
    f = np.vectorize(lambda q: kernels.kernel_function(name, dim)(q)[0])(r / h)
    g = np.vectorize(lambda q: kernels.kernel_function(name, dim)(q)[1])(r / h)
    sigma = module.SIGMA[dim - 1]
    return sigma * f / h**dim, sigma * g / h ** (dim + 2)


def density(x, m, h, name, dim):
    """rho_i = sum_j m_j W(|x_i - x_j|, h)."""
    _, r = pair_geometry(x, dim)
    w, _ = kernel_values(name, dim, r, h)
    return w @ m


def pressure_acceleration(x, m, rho, P, h, name, dim):
    """-sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij as a (3, N) array."""
    dx, r = pair_geometry(x, dim)
    _, F = kernel_values(name, dim, r, h)
    coef = m[None, :] * (P / rho**2)[:, None] + m[None, :] * (P / rho**2)[None, :]
    acc = np.zeros_like(x)
    acc[:dim] = -(coef * F * dx).sum(axis=2)
    return acc


def viscosity_terms(x, v, m, rho, cs, h, name, dim, alpha, beta):
    """Monaghan (1992) viscosity: (dv/dt (3, N), du/dt (N,)) summed over approaching pairs."""
    dx, r = pair_geometry(x, dim)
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
