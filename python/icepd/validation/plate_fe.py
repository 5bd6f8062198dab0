"""A Kirchhoff plate on a Winkler foundation with free edges, by conforming finite elements: the
reference that says how far a finite floating plate's deflection is from the infinite plate's closed
form (docs/validation.md, water_plate). Bogner-Fox-Schmit rectangles (bicubic Hermite, degrees of
freedom w, w_x, w_y, w_xy per node) on a uniform square grid; free edges are natural boundary
conditions, so nothing is constrained. On a tensor-product grid every element matrix is a product of
one-dimensional Hermite matrices, so the global stiffness is a sum of Kronecker products of the global
1D matrices. Needs scipy (a test dependency, not the engine's)."""

import numpy as np


def _hermite_1d(n, length):
    """Global cubic Hermite matrices on n equal elements: ∫HH, ∫H'H', ∫H''H'' and ∫H''H (values and
    slopes alternating per node)."""
    a = length / n
    g, wg = np.polynomial.legendre.leggauss(6)  # exact for the degree-6 products
    s, w = 0.5 * (g + 1), 0.5 * wg * a
    h0 = np.array([1 - 3 * s**2 + 2 * s**3, a * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, a * (s**3 - s**2)])
    h1 = np.array([6 * s**2 - 6 * s, a * (1 - 4 * s + 3 * s**2), 6 * s - 6 * s**2, a * (3 * s**2 - 2 * s)]) / a
    h2 = np.array([12 * s - 6, a * (6 * s - 4), 6 - 12 * s, a * (6 * s - 2)]) / a**2
    m = 2 * (n + 1)
    mats = [np.zeros((m, m)) for _ in range(4)]
    for e in range(n):
        idx = np.ix_(range(2 * e, 2 * e + 4), range(2 * e, 2 * e + 4))
        for mat, (p, q) in zip(mats, [(h0, h0), (h1, h1), (h2, h2), (h2, h0)]):
            mat[idx] += (p * w) @ q.T
    return mats


def free_plate_centre_load(stiffness, nu, k, load, half, n):
    """Deflection along the x axis (y = 0) of a free square plate of side 2 `half` (flexural rigidity
    `stiffness`, Poisson's ratio `nu`) on a Winkler foundation of modulus `k` under `load` on its centre:
    (x, w) on n + 1 nodes, n even."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla

    if n % 2:
        raise ValueError("n must be even (a node at the centre)")
    m0, m1, m2, a = (sp.csr_matrix(x) for x in _hermite_1d(n, 2 * half))
    kr = sp.kron
    # D ∫ (w_xx² + w_yy² + 2ν w_xx w_yy + 2(1−ν) w_xy²) + k ∫ w²
    kmat = stiffness * (kr(m2, m0) + kr(m0, m2) + nu * (kr(a, a.T) + kr(a.T, a)) + 2 * (1 - nu) * kr(m1, m1)) \
        + k * kr(m0, m0)
    m, c = 2 * (n + 1), n // 2
    f = np.zeros(kmat.shape[0])
    f[2 * c * m + 2 * c] = load
    w = sla.spsolve(kmat.tocsc(), f).reshape(m, m)[0::2, 0::2]
    return np.linspace(-half, half, n + 1), w[:, c]
