"""The sparse GP-LVM objective: Titsias' variational bound plus the diagonal inducing-point prior.

Thesis §3.i–3.k. Data Y (N × D), latent points X (N × q), inducing inputs Z (M × q), an ARD RBF
kernel ``k(x, z) = s² exp(−½ Σ_j (x_j − z_j)² / ℓ_j²)`` and Gaussian noise σ². The D output
dimensions share the kernel. The thesis does not name its kernel; two optional terms can be added
to the RBF (:func:`kernel`), as Lawrence's FGPLVM toolbox and GPy build theirs: a bias b (a constant)
and an ARD linear term Σ_j w_j x_j z_j. The bound of eq. 30, summed over the outputs:

    F = Σ_d log N(y_d | 0, σ² I + Q_NN) − D / (2σ²) tr(K_NN − Q_NN),   Q_NN = K_NM K_MM⁻¹ K_MN,

computed in O(N M² + N M D) through Cholesky factors: with K_MM + jitter·I = L Lᵀ,
A = L⁻¹ K_MN / σ, B = I + A Aᵀ = L_B L_Bᵀ and c = L_B⁻¹ A Y / σ,

    F = −ND/2 log(2πσ²) − D Σ log diag L_B − ‖Y‖² / (2σ²) + ‖c‖² / 2 − D/(2σ²) Σ k(x_n, x_n) + D/2 tr(A Aᵀ).

The clustering prior (eq. 38): ``√D(Z) ~ N(0, β⁻¹)`` with ``D(Z) = Σ_{i≠j} k(z_i, z_j)``, the l1 norm
of the off-diagonal entries of K_MM (an RBF kernel is positive), using the GP kernel's own
hyper-parameters (the coupling of thesis [106]). With a bias or linear term, D(Z) sums the RBF part
only: the prior is about how near the inducing points lie to each other, which the RBF part measures;
a bias adds the same b to every entry (on the full K_MM the prior would push b to 0, not the points
apart) and a linear term grows with the points' distance from the origin, not from each other:

    log p(Z) = −β D(Z) / 2 + ½ log β − ½ log 2π          (β > 0; no prior when β = 0).

The latent prior p(X) of eq. 35–36: the thesis's GP-LVM follows [138]'s uninformative prior (none);
a Gaussian ``x_n ~ N(0, α⁻¹ I)`` (precision α) is the usual informative choice:

    log p(X) = −α ‖X‖²_F / 2 + N q / 2 · log(α / 2π)     (α > 0; none when α = 0).

Parameters are optimised in log space (s², ℓ, σ²), so they stay positive. The functions are
written in ``jax.numpy`` (64-bit: importing :mod:`holigrasp.gplvm` switches JAX to float64), so
the objective is differentiated exactly by reverse-mode automatic differentiation and compiled
with ``jax.jit``; the tests check the gradient against finite differences and the bound against
GPy's ``SparseGPLVM``.
"""

from __future__ import annotations

import jax.numpy as anp
from jax.scipy.linalg import solve_triangular

JITTER = 1e-6  # added to K_MM's diagonal (GPy's VarDTC adds 1e-8; with jitter=1e-8 the bounds agree exactly)


def rbf(A, B, log_variance, log_lengthscales, xp=anp):
    """ARD RBF kernel matrix between the rows of A (n × q) and B (m × q).

    ``xp`` is the array module: ``jax.numpy`` inside the objective, ``numpy`` for a fitted model's
    kernel (an eager JAX call would compile every operation anew for each new shape).
    """
    a = A / xp.exp(log_lengthscales)
    b = B / xp.exp(log_lengthscales)
    sq = xp.sum(a**2, 1)[:, None] + xp.sum(b**2, 1)[None, :] - 2.0 * xp.dot(a, b.T)
    return xp.exp(log_variance) * xp.exp(-0.5 * xp.maximum(sq, 0.0))


def kernel(A, B, log_variance, log_lengthscales, log_bias=None, log_linear=None, xp=anp):
    """The GP's kernel matrix between the rows of A (n × q) and B (m × q): the ARD RBF (:func:`rbf`), plus the
    bias exp(``log_bias``) and the linear term Σ_j w_j a_j b_j with w = exp(``log_linear``) (q,) where given."""
    K = rbf(A, B, log_variance, log_lengthscales, xp)
    if log_bias is not None:
        K = K + xp.exp(log_bias)
    if log_linear is not None:
        K = K + xp.dot(A * xp.exp(log_linear), B.T)
    return K


def kernel_diagonal(A, log_variance, log_bias=None, log_linear=None, xp=anp):
    """(n,) k(a_n, a_n) of :func:`kernel`: s² (+ b) (+ Σ_j w_j a_nj²)."""
    diagonal = xp.exp(log_variance) * xp.ones(A.shape[0])
    if log_bias is not None:
        diagonal = diagonal + xp.exp(log_bias)
    if log_linear is not None:
        diagonal = diagonal + xp.sum(A**2 * xp.exp(log_linear), 1)
    return diagonal


def titsias_bound(Y, X, Z, log_variance, log_lengthscales, log_noise, jitter=JITTER, log_bias=None, log_linear=None):
    """F of eq. 30 summed over the D columns of Y (module docstring); ``jitter`` is added to K_MM's diagonal;
    ``log_bias``, ``log_linear``: the kernel's optional terms (:func:`kernel`)."""
    n, d = Y.shape
    m = Z.shape[0]
    noise = anp.exp(log_noise)
    sigma = anp.sqrt(noise)
    Kmm = kernel(Z, Z, log_variance, log_lengthscales, log_bias, log_linear) + jitter * anp.eye(m)
    Kmn = kernel(Z, X, log_variance, log_lengthscales, log_bias, log_linear)
    L = anp.linalg.cholesky(Kmm)
    A = solve_triangular(L, Kmn, lower=True) / sigma
    AAT = anp.dot(A, A.T)
    LB = anp.linalg.cholesky(anp.eye(m) + AAT)
    c = solve_triangular(LB, anp.dot(A, Y), lower=True) / sigma
    if log_bias is None and log_linear is None:
        trace_knn = 0.5 * d * n * anp.exp(log_variance) / noise  # Σ_n k(x_n, x_n) = n s² for the RBF alone
    else:
        trace_knn = 0.5 * d * anp.sum(kernel_diagonal(X, log_variance, log_bias, log_linear)) / noise
    return (
        -0.5 * n * d * (anp.log(2 * anp.pi) + log_noise)
        - d * anp.sum(anp.log(anp.diag(LB)))
        - 0.5 * anp.sum(Y**2) / noise
        + 0.5 * anp.sum(c**2)
        - trace_knn
        + 0.5 * d * anp.trace(AAT)
    )


def off_diagonal_sum(Z, log_variance, log_lengthscales):
    """D(Z) of eq. 38: the sum of the off-diagonal entries of K_MM."""
    K = rbf(Z, Z, log_variance, log_lengthscales)
    return anp.sum(K) - anp.sum(anp.diag(K))


def clustering_log_prior(Z, log_variance, log_lengthscales, beta):
    """log p(Z | θ, β) of eq. 38; 0 when β = 0 (the plain sparse GP-LVM). β may be a traced value."""
    safe = anp.maximum(beta, 1e-300)
    value = -0.5 * beta * off_diagonal_sum(Z, log_variance, log_lengthscales) + 0.5 * anp.log(safe / (2 * anp.pi))
    return anp.where(beta > 0, value, 0.0)


def latent_log_prior(X, precision):
    """log p(X) of eq. 35–36 under x_n ~ N(0, α⁻¹ I) (module docstring); 0 when α = 0 (the uninformative prior)."""
    n, q = X.shape
    safe = anp.maximum(precision, 1e-300)
    value = -0.5 * precision * anp.sum(X**2) + 0.5 * n * q * anp.log(safe / (2 * anp.pi))
    return anp.where(precision > 0, value, 0.0)
