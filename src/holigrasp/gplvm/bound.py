"""The sparse GP-LVM objective: Titsias' variational bound plus the two priors, with its analytic gradient.

Thesis §3.i–3.k. Data Y (N × D), latent points X (N × q), inducing inputs Z (M × q), an ARD RBF
kernel ``k(x, z) = s² exp(−½ Σ_j (x_j − z_j)² / ℓ_j²)`` and Gaussian noise σ². The D output
dimensions share the kernel. The thesis does not name its kernel; two optional terms can be added
to the RBF (:func:`kernel`), as Lawrence's FGPLVM toolbox and GPy build theirs: a bias b (a constant)
and an ARD linear term Σ_j w_j x_j z_j. The bound of eq. 30, summed over the outputs:

    F = Σ_d log N(y_d | 0, σ² I + Q_NN) − D / (2σ²) tr(K_NN − Q_NN),   Q_NN = K_NM K_MM⁻¹ K_MN.

With K = K_MM + jitter·I, P = K_MN K_NM, S = K + P / σ² (Σ⁻¹ of eq. 31) and C = K_MN Y (Woodbury
and the matrix determinant lemma), in O(N M² + N M D):

    F = −ND/2 log(2πσ²) − D/2 (log|S| − log|K|) − ‖Y‖² / (2σ²) + tr(Cᵀ S⁻¹ C) / (2σ⁴)
        − D/(2σ²) Σ_n k(x_n, x_n) + D/(2σ²) tr(K⁻¹ P).

The clustering prior (eq. 38): ``√D(Z) ~ N(0, β⁻¹)`` with ``D(Z) = Σ_{i≠j} k(z_i, z_j)``, the l1 norm
of the off-diagonal entries of K_MM (an RBF kernel is positive), using the GP kernel's own
hyper-parameters (the coupling of thesis [106]). With a bias or linear term, D(Z) sums the RBF part
only: the prior is about how near the inducing points lie to each other, which the RBF part measures;
a bias adds the same b to every entry (on the full K_MM the prior would push b to 0, not the points
apart) and a linear term grows with the points' distance from the origin, not from each other:

    log p(Z) = −β D(Z) / 2 + ½ log β − ½ log 2π          (β > 0; no prior when β = 0).

Eq. 38 sums the covariances k(z_i, z_j), so the prior's weight grows with the kernel variance s²,
which follows the data's units: one β penalises raw and standardised data differently. The thesis
argues from correlations ("zero correlation implies independence"), so ``correlation=True`` sums
k(z_i, z_j) / s² instead (unit-free, ≤ M(M − 1); its derivative with respect to s² is zero).

The latent prior p(X) of eq. 35–36: the thesis's GP-LVM follows [138]'s uninformative prior (none);
a Gaussian ``x_n ~ N(0, α⁻¹ I)`` (precision α) is the usual informative choice:

    log p(X) = −α ‖X‖²_F / 2 + N q / 2 · log(α / 2π)     (α > 0; none when α = 0).

The gradient is analytic (:func:`_terms`): with S⁻¹ C = E, the derivatives of F with respect to
the kernel matrices are

    G_S = −D/2 S⁻¹ − E Eᵀ / (2σ⁴),   ∂F/∂K = G_S + D/2 K⁻¹ − D/(2σ²) K⁻¹ P K⁻¹,
    ∂F/∂K_MN = 2 (G_S / σ² + D/(2σ²) K⁻¹) K_MN + E Yᵀ / σ⁴,

and the chain rule through each kernel entry gives X, Z and the hyper-parameters (K_MM is
symmetric, so an inducing point gets both of its entries' derivatives). Parameters are optimised in
log space (s², ℓ, σ², b, w), so they stay positive. It is compiled with numba once for every
problem shape (the arguments' types do not change with N, M or q) and cached on disk: JAX's
automatic differentiation of the same bound (the project's earlier objective) took 0.5–0.8 ms per
evaluation on 238 Vowel rows with 11 inducing points, compiled anew for every shape (tens of
seconds per split of the clustering protocol); this takes 0.13–0.19 ms. The tests check the
gradient against finite differences and the bound and its gradient against GPy's
``SparseGPLVM``. The kernel functions below (NumPy) give a fitted model's kernel matrices.
"""

from __future__ import annotations

import numba
import numpy as np

JITTER = 1e-6  # added to K_MM's diagonal (GPy's VarDTC adds 1e-8; with jitter=1e-8 the bounds agree exactly)
FAILED = 1e25  # the negative objective of a point whose Cholesky factorisation fails: the line search backs off


def rbf(A, B, log_variance, log_lengthscales):
    """ARD RBF kernel matrix between the rows of A (n × q) and B (m × q)."""
    a = A / np.exp(log_lengthscales)
    b = B / np.exp(log_lengthscales)
    sq = np.sum(a**2, 1)[:, None] + np.sum(b**2, 1)[None, :] - 2.0 * np.dot(a, b.T)
    return np.exp(log_variance) * np.exp(-0.5 * np.maximum(sq, 0.0))


def kernel(A, B, log_variance, log_lengthscales, log_bias=None, log_linear=None):
    """The GP's kernel matrix between the rows of A (n × q) and B (m × q): the ARD RBF (:func:`rbf`), plus the
    bias exp(``log_bias``) and the linear term Σ_j w_j a_j b_j with w = exp(``log_linear``) (q,) where given."""
    K = rbf(A, B, log_variance, log_lengthscales)
    if log_bias is not None:
        K = K + np.exp(log_bias)
    if log_linear is not None:
        K = K + np.dot(A * np.exp(log_linear), B.T)
    return K


class Layout:
    """Packing of (X, Z, log s², log ℓ, log σ²[, log b][, log w]) into one flat vector.

    log ℓ has q entries for the ARD RBF and one for the isotropic RBF (``ard=False``; the kernel
    functions broadcast it over the q latent dimensions). The optional kernel terms (``bias``: b,
    ``linear``: w of length q) come last, so the RBF's layout is the same with or without them.
    """

    def __init__(self, n: int, m: int, q: int, bias: bool = False, linear: bool = False, ard: bool = True):
        self.n, self.m, self.q, self.bias, self.linear = n, m, q, bias, linear
        self.lengthscales = q if ard else 1
        self.size = n * q + m * q + 1 + self.lengthscales + 1 + int(bias) + q * int(linear)

    def unpack(self, theta):
        """(X, Z, log s², log ℓ, log σ², log b or None, log w or None)."""
        n, m, q, ell = self.n, self.m, self.q, self.lengthscales
        X = theta[: n * q].reshape(n, q)
        Z = theta[n * q : n * q + m * q].reshape(m, q)
        rest = theta[n * q + m * q :]
        extra = rest[2 + ell :]
        log_bias = extra[0] if self.bias else None
        log_linear = extra[int(self.bias) : int(self.bias) + q] if self.linear else None
        return X, Z, rest[0], rest[1 : 1 + ell], rest[1 + ell], log_bias, log_linear

    @staticmethod
    def pack(X, Z, log_variance, log_lengthscales, log_noise, log_bias=None, log_linear=None) -> np.ndarray:
        extra = ([] if log_bias is None else [log_bias]) + ([] if log_linear is None else list(log_linear))
        return np.concatenate([X.ravel(), Z.ravel(), [log_variance], log_lengthscales, [log_noise], extra])


@numba.njit(cache=True, nogil=True)
def _rbf_matrix(A, B, s2, inv_ell2):  # pragma: no cover - compiled
    """(len(A), len(B)) RBF kernel matrix s² exp(−½ Σ_a (A_ia − B_ja)² / ℓ_a²), with ``inv_ell2`` = 1 / ℓ²."""
    out = np.empty((A.shape[0], B.shape[0]))
    for i in range(A.shape[0]):
        for j in range(B.shape[0]):
            acc = 0.0
            for a in range(A.shape[1]):
                t = A[i, a] - B[j, a]
                acc += t * t * inv_ell2[a]
            out[i, j] = s2 * np.exp(-0.5 * acc)
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy")  # a division by zero gives ∞ or NaN, not an exception
def _terms(theta, Y, n, m, q, n_ell, bias, linear, beta, alpha, jitter, correlation):  # pragma: no cover - compiled
    """(F, log p(Z), log p(X), their negated sum −(F + log p(Z) + log p(X)), its gradient with respect to theta,
    whether that value and gradient are finite) at ``theta`` (:class:`Layout`; module docstring).

    The negation and the finiteness checks are here rather than in NumPy between L-BFGS-B's evaluations
    (:func:`negative_objective`): the same numbers, 139 against 155 µs per evaluation on 238 Vowel rows, and
    one compiled function (a second one calling this took another 8 s to compile on a fresh machine).
    Raises numpy's LinAlgError when K or S is not positive definite."""
    d = Y.shape[1]
    X = np.ascontiguousarray(theta[: n * q]).reshape((n, q))
    Z = np.ascontiguousarray(theta[n * q : n * q + m * q]).reshape((m, q))
    at = n * q + m * q
    s2 = np.exp(theta[at])
    ell = np.empty(q)
    for a in range(q):
        ell[a] = np.exp(theta[at + 1 + (a if n_ell == q else 0)])
    noise = np.exp(theta[at + 1 + n_ell])
    b = np.exp(theta[at + 2 + n_ell]) if bias else 0.0
    w = np.zeros(q)
    if linear:
        for a in range(q):
            w[a] = np.exp(theta[at + 2 + n_ell + int(bias) + a])
    inv_ell2 = 1.0 / ell**2

    # the kernel matrices: RBF parts (for the prior and the RBF's derivatives) and the whole kernel
    rbf_mm, rbf_mn = _rbf_matrix(Z, Z, s2, inv_ell2), _rbf_matrix(Z, X, s2, inv_ell2)
    K, Kmn = rbf_mm + b, rbf_mn + b
    if linear:
        K += (Z * w) @ Z.T
        Kmn += (Z * w) @ X.T
    for j in range(m):
        K[j, j] += jitter
    psi0 = n * (s2 + b) + np.sum(X * X * w)  # Σ_n k(x_n, x_n)

    P = Kmn @ Kmn.T
    C = Kmn @ Y
    S = K + P / noise
    L_K, L_S = np.linalg.cholesky(K), np.linalg.cholesky(S)
    inv_L_K, inv_L_S = np.linalg.inv(L_K), np.linalg.inv(L_S)
    K_inv, S_inv = inv_L_K.T @ inv_L_K, inv_L_S.T @ inv_L_S
    E = S_inv @ C
    yy, tr_KiP, cSc = np.sum(Y * Y), np.sum(K_inv * P), np.sum(C * E)
    bound = (-0.5 * n * d * (np.log(2.0 * np.pi) + np.log(noise))
             - d * (np.sum(np.log(np.diag(L_S))) - np.sum(np.log(np.diag(L_K))))
             - 0.5 * yy / noise + 0.5 * cSc / noise**2 - 0.5 * d * psi0 / noise + 0.5 * d * tr_KiP / noise)  # fmt: skip

    G_S = -0.5 * d * S_inv - 0.5 * (E @ E.T) / noise**2
    G_K = G_S + 0.5 * d * K_inv - 0.5 * d * (K_inv @ P @ K_inv) / noise
    G_mn = 2.0 * (G_S / noise + 0.5 * d * K_inv / noise) @ Kmn + (E / noise**2) @ Y.T
    d_noise = (-0.5 * n * d / noise - np.sum(G_S * P) / noise**2 + 0.5 * yy / noise**2 - cSc / noise**3
               + 0.5 * d * psi0 / noise**2 - 0.5 * d * tr_KiP / noise**2)  # fmt: skip

    log_pz, G_rbf_mm, g_var = 0.0, G_K.copy(), -0.5 * d * n * s2 / noise  # the prior reaches the RBF part of K_MM only
    if beta > 0:
        weight = beta / s2 if correlation else beta  # per covariance entry
        log_pz = -0.5 * weight * (np.sum(rbf_mm) - np.trace(rbf_mm)) + 0.5 * np.log(beta / (2.0 * np.pi))
        G_rbf_mm -= 0.5 * weight
        for j in range(m):
            G_rbf_mm[j, j] += 0.5 * weight
        if correlation:  # the loop below adds the prior's s² derivative through G_rbf_mm; a correlation has none
            g_var += 0.5 * weight * (np.sum(rbf_mm) - np.trace(rbf_mm))
    log_px = 0.0
    if alpha > 0:
        log_px = -0.5 * alpha * np.sum(X * X) + 0.5 * n * q * np.log(alpha / (2.0 * np.pi))

    grad = np.zeros(theta.size)
    gX, gZ = np.zeros((n, q)), np.zeros((m, q))
    g_ell = np.zeros(q)
    for j in range(m):
        for i in range(n):
            v = G_mn[j, i] * rbf_mn[j, i]
            g_var += v
            for a in range(q):
                t = (Z[j, a] - X[i, a]) * inv_ell2[a]
                gX[i, a] += v * t
                gZ[j, a] -= v * t
                g_ell[a] += v * t * (Z[j, a] - X[i, a])
        for k in range(m):
            v = G_rbf_mm[j, k] * rbf_mm[j, k]
            g_var += v
            for a in range(q):
                t = (Z[k, a] - Z[j, a]) * inv_ell2[a]
                gZ[j, a] += 2.0 * v * t
                g_ell[a] += v * t * (Z[k, a] - Z[j, a])
    if linear:
        G_nZ, G_KZ = G_mn.T @ Z, G_K @ Z
        gX += G_nZ * w - d / noise * X * w
        gZ += (G_mn @ X) * w + 2.0 * G_KZ * w
        g_w = w * (np.sum(G_nZ * X, axis=0) + np.sum(G_KZ * Z, axis=0) - 0.5 * d / noise * np.sum(X * X, axis=0))
        grad[at + 2 + n_ell + int(bias) : at + 2 + n_ell + int(bias) + q] = g_w
    if bias:
        grad[at + 2 + n_ell] = b * (np.sum(G_mn) + np.sum(G_K) - 0.5 * d * n / noise)
    gX -= alpha * X
    grad[: n * q] = gX.ravel()
    grad[n * q : at] = gZ.ravel()
    grad[at] = g_var
    if n_ell == q:
        grad[at + 1 : at + 1 + q] = g_ell
    else:
        grad[at + 1] = np.sum(g_ell)
    grad[at + 1 + n_ell] = d_noise * noise
    value = -(bound + log_pz + log_px)
    finite = np.isfinite(value)
    for g in grad:
        finite = finite and np.isfinite(g)
    return bound, log_pz, log_px, value, -grad, finite


def _evaluate(theta, Y, layout: Layout, beta: float, latent_precision: float, jitter: float, correlation: bool):
    """:func:`_terms` at ``theta``, its arguments in the types it was compiled for."""
    return _terms(np.ascontiguousarray(theta, dtype=np.float64), np.ascontiguousarray(Y, dtype=np.float64),
                  layout.n, layout.m, layout.q, layout.lengthscales, layout.bias, layout.linear, float(beta),
                  float(latent_precision), float(jitter), bool(correlation))  # fmt: skip


def objective_terms(theta, Y, layout: Layout, beta: float = 0.0, latent_precision: float = 0.0,
                    jitter: float = JITTER, correlation: bool = False) -> tuple[float, float, float]:  # fmt: skip
    """(F of eq. 30, log p(Z) of eq. 38, log p(X) of eq. 36) at ``theta`` (:class:`Layout`) for centred data Y (N × D);
    ``correlation``: the prior on K_MM's correlations (module docstring)."""
    bound, log_pz, log_px, *_ = _evaluate(theta, Y, layout, beta, latent_precision, jitter, correlation)
    return float(bound), float(log_pz), float(log_px)


def negative_objective(theta, Y, layout: Layout, beta: float = 0.0, latent_precision: float = 0.0,
                       jitter: float = JITTER, correlation: bool = False) -> tuple[float, np.ndarray]:  # fmt: skip
    """(−(F + log p(Z) + log p(X)), its gradient) for scipy's L-BFGS-B; a point where K_MM or Σ⁻¹ is not positive
    definite, or the value is not finite, reads as :data:`FAILED` with a zero gradient, so the line search backs off."""
    try:
        *_, value, grad, finite = _evaluate(theta, Y, layout, beta, latent_precision, jitter, correlation)
    except np.linalg.LinAlgError:
        return FAILED, np.zeros(len(theta))
    return (float(value), grad) if finite else (FAILED, np.zeros(len(theta)))
