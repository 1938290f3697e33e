"""Latent positions of new data: the sparse GP's predictive likelihood per point and its modified Newton method.

Thesis eq. 29 with q(f_M) of eq. 31–32. For a trained model (inducing inputs Z, M × q; noise σ²;
K_MM = L_mm L_mmᵀ with jitter; Σ⁻¹ = K_MM + K_MN K_NM / σ² = L_Σ L_Σᵀ; mean weights
W = Σ K_MN Y / σ², M × D) a new data row y (D,) placed at latent x (q,) has the negative
predictive log-likelihood (up to a constant)

    f(x) = ½ ‖y − Wᵀ k‖² / v + ½ D log v,    v = k(x, x) − ‖L_mm⁻¹ k‖² + ‖L_Σ⁻¹ k‖² + σ²,

with k = k(x, Z) (M,) the GP's kernel (:func:`holigrasp.gplvm.bound.kernel`: the ARD RBF
s² exp(−½ Σ_a (x_a − z_a)² / ℓ_a²), optionally plus a bias b and the linear term Σ_a w_a x_a z_a).
Its gradient and Hessian are analytic. With J = ∂k/∂x (M × q), R = ‖r‖², r = y − Wᵀ k,
a = L_mm⁻¹ k and b = L_Σ⁻¹ k:

    R_a = −2 rᵀ Wᵀ J_a,   R_ab = 2 (Wᵀ J_a)ᵀ (Wᵀ J_b) − 2 Σ_j (W r)_j ∂²k_j / ∂x_a ∂x_b,
    v_a = ∂_a k(x, x) − 2 aᵀ L_mm⁻¹ J_a + 2 bᵀ L_Σ⁻¹ J_a,
    v_ab = ∂²_ab k(x, x) − 2 [(L_mm⁻¹ J_a)ᵀ (L_mm⁻¹ J_b) + Σ_j (L_mm⁻ᵀ a)_j ∂²k_j]
           + 2 [(L_Σ⁻¹ J_a)ᵀ (L_Σ⁻¹ J_b) + Σ_j (L_Σ⁻ᵀ b)_j ∂²k_j],
    f_a = ½ R_a / v + (D − R / v) v_a / (2v),
    f_ab = ½ R_ab / v − ½ (R_a v_b + R_b v_a) / v² + R v_a v_b / v³ − ½ R v_ab / v² + ½ D (v_ab / v − v_a v_b / v²).

The points do not interact, so each is optimised on its own (a point's position does not depend
on the batch it came in): Newton's direction on the Hessian with its eigenvalues replaced by their
magnitudes (at least 1e-8 of the largest; Nocedal & Wright §3.4), so it always descends, then the
longest of 1, ½, … ½¹⁹ that meets Armijo's condition (c₁ = 1e-4). A point stops when no step is
accepted, its move is below :data:`NEWTON_TOL` in every coordinate, or its objective fell by less
than :data:`NEWTON_FTOL` of itself (far from the inducing points the objective flattens towards a
constant and a point would otherwise drift outwards for every iteration allowed).

Compiled with numba (cached on disk), one compilation for every problem shape. The project's
earlier version of this method differentiated the same objective with JAX, compiled anew for
every (D, M, q) and kernel; the tests check the derivatives against finite differences of the
objective written out in NumPy, and the optimum against scipy's L-BFGS-B.
"""

from __future__ import annotations

import numba
import numpy as np

from holigrasp.gplvm.bound import _rbf_matrix
from holigrasp.numba_cache import key_on

NEWTON_HALVINGS = 20  # step lengths 1, ½, … tried per point and Newton iteration
NEWTON_TOL = 1e-10  # a point whose move is below this in every latent coordinate has converged
NEWTON_FTOL = 2.2e-9  # ... or whose objective fell by less than this share (L-BFGS-B's default ftol)


@numba.njit(cache=True, nogil=True)
def _forward(L, B):  # pragma: no cover - compiled
    """L⁻¹ B for a lower-triangular L (M × M) and B (M × c), by forward substitution."""
    out = np.empty_like(B)
    for c in range(B.shape[1]):
        for i in range(L.shape[0]):
            acc = B[i, c]
            for j in range(i):
                acc -= L[i, j] * out[j, c]
            out[i, c] = acc / L[i, i]
    return out


@numba.njit(cache=True, nogil=True)
def _backward(L, b):  # pragma: no cover - compiled
    """L⁻ᵀ b for a lower-triangular L (M × M) and b (M,), by back substitution."""
    out = np.empty_like(b)
    for i in range(L.shape[0] - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, L.shape[0]):
            acc -= L[j, i] * out[j]
        out[i] = acc / L[i, i]
    return out


@key_on(_rbf_matrix)
@numba.njit(cache=True, nogil=True)
def _kernel_row(x, Z, s2, inv_ell2, bias, w):  # pragma: no cover - compiled
    """(k(x, Z) (M,), its RBF part (M,), k(x, x)) of the GP's kernel at one latent point x (q,)."""
    rbf = _rbf_matrix(x.reshape((1, x.size)), Z, s2, inv_ell2)[0]
    return rbf + bias + Z @ (w * x), rbf, s2 + bias + np.sum(w * x * x)


@key_on(_rbf_matrix)
@numba.njit(cache=True, nogil=True, error_model="numpy")  # a negative variance gives NaN, not an exception
def _value(x, y, Z, W, L_mm, L_sigma, s2, inv_ell2, noise, bias, w):  # pragma: no cover - compiled
    """f(x) of the module docstring for data row y (D,)."""
    k, _, k_xx = _kernel_row(x, Z, s2, inv_ell2, bias, w)
    column = k.reshape((k.size, 1))
    a, b = _forward(L_mm, column)[:, 0], _forward(L_sigma, column)[:, 0]
    var = k_xx - np.sum(a * a) + np.sum(b * b) + noise
    r = y - k @ W
    return 0.5 * np.sum(r * r) / var + 0.5 * y.size * np.log(var)


@key_on(_rbf_matrix)
@numba.njit(cache=True, nogil=True, error_model="numpy")
def _derivatives(x, y, Z, W, L_mm, L_sigma, s2, inv_ell2, noise, bias, w):  # pragma: no cover - compiled
    """(f, ∂f/∂x (q,), ∂²f/∂x² (q, q)) at x (module docstring)."""
    m, q = Z.shape
    k, rbf, k_xx = _kernel_row(x, Z, s2, inv_ell2, bias, w)
    kJ = np.empty((m, 1 + q))  # [k | J]: one triangular solve gives L⁻¹ k and L⁻¹ J
    scaled = np.empty((m, q))  # (x_a − z_ja) / ℓ_a²
    for j in range(m):
        kJ[j, 0] = k[j]
        for a in range(q):
            scaled[j, a] = (x[a] - Z[j, a]) * inv_ell2[a]
            kJ[j, 1 + a] = -rbf[j] * scaled[j, a] + w[a] * Z[j, a]
    solved_mm, solved_sigma = _forward(L_mm, kJ), _forward(L_sigma, kJ)
    a, b = solved_mm[:, 0], solved_sigma[:, 0]
    var = k_xx - np.sum(a * a) + np.sum(b * b) + noise
    r = y - k @ W
    R = np.sum(r * r)
    P = kJ[:, 1:].T.copy() @ W  # (q, D): Wᵀ J, transposed
    Wr = W @ r
    # c_j weighs ∂²k_j in R_ab (−2 (W r)_j) and in v_ab (−2 (L_mm⁻ᵀ a)_j + 2 (L_Σ⁻ᵀ b)_j)
    c_R, c_v = -2.0 * Wr, -2.0 * _backward(L_mm, a) + 2.0 * _backward(L_sigma, b)
    R_a, v_a = np.empty(q), np.empty(q)
    for i in range(q):
        R_a[i] = -2.0 * np.sum(r * P[i])
        v_a[i] = 2.0 * w[i] * x[i] - 2.0 * np.sum(a * solved_mm[:, 1 + i]) + 2.0 * np.sum(b * solved_sigma[:, 1 + i])
    f = 0.5 * R / var + 0.5 * y.size * np.log(var)
    grad = 0.5 * R_a / var + (y.size - R / var) * v_a / (2.0 * var)
    hess = np.empty((q, q))
    for i in range(q):
        for l in range(q):  # noqa: E741
            second_R, second_v = 0.0, 0.0  # Σ_j c_j ∂²k_j / ∂x_i ∂x_l (the RBF part's; the linear term's is 0)
            for j in range(m):
                h = rbf[j] * (scaled[j, i] * scaled[j, l] - (inv_ell2[i] if i == l else 0.0))
                second_R += c_R[j] * h
                second_v += c_v[j] * h
            R_il = 2.0 * np.sum(P[i] * P[l]) + second_R
            v_il = (2.0 * w[i] if i == l else 0.0) + second_v
            v_il += -2.0 * np.sum(solved_mm[:, 1 + i] * solved_mm[:, 1 + l])
            v_il += 2.0 * np.sum(solved_sigma[:, 1 + i] * solved_sigma[:, 1 + l])
            hess[i, l] = (0.5 * R_il / var - 0.5 * (R_a[i] * v_a[l] + R_a[l] * v_a[i]) / var**2
                          + R * v_a[i] * v_a[l] / var**3 - 0.5 * R * v_il / var**2
                          + 0.5 * y.size * (v_il / var - v_a[i] * v_a[l] / var**2))  # fmt: skip
    return f, grad, hess


@key_on(_rbf_matrix)
@numba.njit(cache=True, nogil=True, error_model="numpy")
def _newton(X0, Y, Z, W, L_mm, L_sigma, s2, inv_ell2, noise, bias, w, max_iter):  # pragma: no cover - compiled
    """(N, q) latent points after at most ``max_iter`` modified Newton iterations each (module docstring)."""
    X = X0.copy()
    steps = 0.5 ** np.arange(NEWTON_HALVINGS)
    for n in range(X.shape[0]):
        x, y = X[n].copy(), Y[n]
        for _ in range(max_iter):
            f, g, H = _derivatives(x, y, Z, W, L_mm, L_sigma, s2, inv_ell2, noise, bias, w)
            eigenvalues, V = np.linalg.eigh(H)
            magnitude = np.abs(eigenvalues)
            floor = 1e-8 * max(1.0, np.max(magnitude))
            direction = -(V @ ((V.T @ g) / np.maximum(magnitude, floor)))
            slope = np.sum(g * direction)
            accepted, step, f_step = False, 0.0, np.nan
            for s in steps:
                f_trial = _value(x + s * direction, y, Z, W, L_mm, L_sigma, s2, inv_ell2, noise, bias, w)
                if np.isfinite(f_trial) and f_trial <= f + 1e-4 * s * slope:
                    accepted, step, f_step = True, s, f_trial
                    break
            if not accepted:
                break
            move = step * direction
            x = x + move
            if np.max(np.abs(move)) <= NEWTON_TOL or f - f_step <= NEWTON_FTOL * max(1.0, abs(f)):
                break
        X[n] = x
    return X


def _arguments(Z, W, L_mm, L_sigma, variance, lengthscales, noise, bias, linear):
    q = Z.shape[1]
    contiguous = [np.ascontiguousarray(a, dtype=np.float64) for a in (Z, W, L_mm, L_sigma)]
    with np.errstate(over="ignore"):  # a lengthscale ARD sent to ∞ (or near it): that dimension is ignored, 1 / ℓ² = 0
        inv_ell2 = 1.0 / np.broadcast_to(np.asarray(lengthscales, np.float64), (q,)) ** 2
    w = np.zeros(q) if linear is None else np.ascontiguousarray(linear, dtype=np.float64)
    return (*contiguous, float(variance), np.ascontiguousarray(inv_ell2), float(noise), float(bias), w)


def point_derivatives(x, y, Z, W, L_mm, L_sigma, variance, lengthscales, noise, bias=0.0, linear=None):
    """(f, ∂f/∂x, ∂²f/∂x²) of the module docstring at one latent point x (q,) for data row y (D,).

    ``variance`` s², ``lengthscales`` ℓ (q,) and ``noise`` σ² are the fitted kernel's; ``bias`` b and
    ``linear`` w (q,) its optional terms (0 and None without them)."""
    args = _arguments(Z, W, L_mm, L_sigma, variance, lengthscales, noise, bias, linear)
    f, g, H = _derivatives(np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64), *args)
    return float(f), g, H


def newton_latent(X0, Y, Z, W, L_mm, L_sigma, variance, lengthscales, noise, bias=0.0, linear=None,
                  max_iter=300) -> np.ndarray:  # fmt: skip
    """(N, q) latent points of the centred data rows Y (N × D), each from its start in X0 (N × q) (module docstring;
    the arguments as :func:`point_derivatives`')."""
    args = _arguments(Z, W, L_mm, L_sigma, variance, lengthscales, noise, bias, linear)
    return _newton(np.ascontiguousarray(X0, dtype=np.float64), np.ascontiguousarray(Y, dtype=np.float64), *args,
                   int(max_iter))  # fmt: skip
