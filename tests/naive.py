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
