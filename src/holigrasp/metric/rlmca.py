"""RLMCA: regularised, class-balanced Large Margin Component Analysis (thesis §3.d–3.e, eq. 42).

Learns a linear map ``L`` (d × D) such that each point's k target neighbours (its nearest
same-class points in the input space) come close and points of other classes ("impostors")
stay a unit margin further away:

    ε(L) = Σ_i Σ_{j ∈ N_k(i)} w_i ‖L(x_i − x_j)‖²
         + c Σ_i Σ_{j ∈ N_k(i)} Σ_l w_i y_il h(‖L(x_i − x_j)‖² − ‖L(x_i − x_l)‖² + 1)
         + λ Σ_m ‖L_{:,m}‖₂                                                     (eq. 42)

with ``y_il = 1`` when i and l have different labels, class weights ``w_i = N / N_{y_i}``
(eq. 13; all 1 when ``balanced=False``), and the l1/l2 column penalty of eq. 15. LMCA is
``lam=0``, "LMCA-OD" is ``n_components = D``.

Choices where the thesis is ambiguous
-------------------------------------
* The smooth hinge. Eq. 12 as printed (0 for z ≤ 0, ½(1 − z)² on (0, 1), z − ½ for z ≥ 1) is
  discontinuous at z = 1. We use the continuous, differentiable form of Torresani & Lee's
  LMCA: h(z) = 0 for z ≤ 0, ½z² for 0 < z < 1, z − ½ for z ≥ 1 (Rennie & Srebro's smooth
  hinge of 1 − z). ``loss="hinge"`` uses [z]₊ instead (the cheaper approximation §3.d.1 uses
  during cross-validation).
* Optimisation. For λ = 0 the objective is smooth and its gradient (eq. 11) goes to L-BFGS
  (scipy). For λ > 0 the l1/l2 term is not differentiable at a zero column, and plain
  gradient descent with eq. 16's subgradient only shrinks columns towards zero; we use
  accelerated proximal gradient (FISTA with backtracking) instead: a gradient step on the
  smooth part, then the proximal map of λ Σ‖L_m‖, which scales column m by
  max(0, 1 − tλ/‖L_m‖) and so sets irrelevant columns exactly to zero. The full gradient of
  eq. 42 (eq. 11 + eq. 16) is :func:`rlmca_loss_grad`. A column counts as zero when its norm
  is below ``zero_tol`` times the largest one (:meth:`nonzero_columns`).

The gradient is computed through N × N weight matrices: with ``A[i, j]`` the total weight of
pair (i, j) in the objective, ``2L Σ A_ij (x_i − x_j)(x_i − x_j)ᵀ = 2 Zᵀ (diag(A1 + Aᵀ1) − A − Aᵀ) X``
with ``Z = X Lᵀ``,
so one evaluation costs O(kN² + dN² + dND) whatever the number of active triplets.
"""

from __future__ import annotations

import warnings
from numbers import Integral, Real

import numpy as np
from scipy.optimize import minimize
from sklearn.base import BaseEstimator, TransformerMixin, _fit_context
from sklearn.decomposition import PCA
from sklearn.exceptions import ConvergenceWarning
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import Pipeline
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data


def smooth_hinge(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """h(z) and h'(z) of the smooth hinge (module docstring)."""
    slope = np.clip(z, 0.0, 1.0)
    # for z <= 0: 0; on (0, 1): z²/2; for z >= 1: z - 1/2  ==  slope * (z - slope / 2)
    return slope * (z - 0.5 * slope), slope


def hinge(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """[z]₊ and its derivative (1 where z > 0)."""
    return np.maximum(z, 0.0), (z > 0).astype(float)


LOSSES = {"smooth_hinge": smooth_hinge, "hinge": hinge}


def squared_distances(Z: np.ndarray) -> np.ndarray:
    """(N, N) squared Euclidean distances between the rows of Z, clipped at 0."""
    sq = (Z**2).sum(1)
    return np.maximum(sq[:, None] + sq[None, :] - 2.0 * Z @ Z.T, 0.0)


def target_neighbours(X: np.ndarray, y: np.ndarray, k: int) -> np.ndarray:
    """(N, k) indices of each point's k nearest same-class points in the input space."""
    dist = squared_distances(X)
    same = y[:, None] == y[None, :]
    np.fill_diagonal(same, False)
    dist = np.where(same, dist, np.inf)
    return np.argsort(dist, axis=1, kind="stable")[:, :k]


def pair_weighted_gradient(Z: np.ndarray, X: np.ndarray, A: np.ndarray) -> np.ndarray:
    """``2 L Σ_ij A_ij (x_i − x_j)(x_i − x_j)ᵀ`` as ``2 Zᵀ S X`` with Z = X Lᵀ (d × D).

    S = diag(A1 + Aᵀ1) − A − Aᵀ, so the cost is O(dN² + dND): no D × D matrix, no outer product.
    """
    degree = A.sum(1) + A.sum(0)
    ZS = (Z * degree[:, None]).T - Z.T @ A - Z.T @ A.T
    return 2.0 * ZS @ X


def margin_pair_weights(
    dist: np.ndarray,
    targets: np.ndarray,
    impostor_mask: np.ndarray,
    weights: np.ndarray,
    pull: float,
    push: float,
    loss: str,
) -> tuple[float, np.ndarray]:
    """Value and pair weights of the large-margin objective shared by LMCA (eq. 10) and LMNN (eq. 6).

    ``pull Σ_i Σ_{j∈N_k(i)} w_i d_ij + push Σ_{i,j,l} w_i y_il h(d_ij − d_il + 1)`` for (N, N) squared
    distances ``dist``; the (N, N) matrix ``A`` holds ∂value/∂d_ij, so the gradient with respect
    to any parameterisation of the distances follows from ``A`` alone (:func:`pair_weighted_gradient`).
    """
    n, k = targets.shape
    rows = np.arange(n)[:, None]
    d_target = dist[rows, targets]  # (N, k)
    value = pull * float((weights[:, None] * d_target).sum())
    A = np.zeros((n, n))
    A[rows, targets] = pull * weights[:, None]  # the k targets of a row are distinct: no repeated index pairs
    if push > 0:
        # Only impostors l closer than (farthest target of i) + 1 can give a positive margin; every
        # other triplet has margin <= 0, where h = h' = 0. Dropping them is exact and, once the
        # classes separate, leaves a small fraction of the N² pairs.
        i_idx, l_idx = np.nonzero(impostor_mask & (dist < d_target.max(1)[:, None] + 1.0))
        if len(i_idx):
            margin = d_target[i_idx] - dist[i_idx, l_idx][:, None] + 1.0  # (P, k): pair (i, l), target slot j
            h, dh = LOSSES[loss](margin)
            value += push * float(weights[i_idx] @ h.sum(1))
            coef = dh * (push * weights[i_idx])[:, None]
            for slot in range(k):  # pairs (i, j): sum over the impostors of i
                A[np.arange(n), targets[:, slot]] += np.bincount(i_idx, weights=coef[:, slot], minlength=n)
            A[i_idx, l_idx] -= coef.sum(1)  # pairs (i, l), each once
    return value, A


def rlmca_loss_grad(
    flat_L: np.ndarray,
    X: np.ndarray,
    targets: np.ndarray,
    impostor_mask: np.ndarray,
    weights: np.ndarray,
    c: float,
    lam: float,
    n_components: int,
    loss: str = "smooth_hinge",
) -> tuple[float, np.ndarray]:
    """Objective eq. 42 and its gradient eq. 11 + eq. 16 with respect to ``L`` (flattened, d × D).

    Parameters
    ----------
    X : (N, D) training data. targets : (N, k) target neighbours. impostor_mask : (N, N) bool,
    y_il. weights : (N,) w_i. c, lam : impostor weight and column penalty.
    """
    L = flat_L.reshape(n_components, X.shape[1])
    Z = X @ L.T
    value, A = margin_pair_weights(squared_distances(Z), targets, impostor_mask, weights, 1.0, c, loss)
    grad = pair_weighted_gradient(Z, X, A)
    if lam > 0:
        norms = np.linalg.norm(L, axis=0)
        value += lam * float(norms.sum())
        grad += lam * np.divide(L, norms, out=np.zeros_like(L), where=norms > 0)
    return value, grad.ravel()


def column_shrink(L: np.ndarray, threshold: float) -> np.ndarray:
    """Proximal map of ``threshold · Σ_m ‖L_m‖₂``: each column scaled by max(0, 1 − threshold/‖L_m‖)."""
    norms = np.linalg.norm(L, axis=0)
    scale = np.maximum(0.0, 1.0 - threshold / np.where(norms > 0, norms, np.inf))
    return L * scale


def proximal_gradient(smooth, L0: np.ndarray, lam: float, max_iter: int, tol: float) -> tuple[np.ndarray, int, bool]:
    """FISTA with backtracking for ``f(L) + lam Σ‖L_m‖``; ``smooth(flat) -> (f, ∇f)``.

    Stops when the objective changes by less than ``tol`` (relative) between iterations.
    Returns (flat L, iterations, converged).
    """
    shape = L0.shape

    def objective(L):
        return smooth(L.ravel())[0] + lam * np.linalg.norm(L, axis=0).sum()

    L = L0.copy()
    momentum, t_k, step = L.copy(), 1.0, 1.0
    previous = objective(L)
    for iteration in range(1, max_iter + 1):
        f_y, g_y = smooth(momentum.ravel())
        g_y = g_y.reshape(shape)
        while True:  # backtracking: the quadratic model must bound f at the new point
            candidate = column_shrink(momentum - step * g_y, step * lam)
            diff = candidate - momentum
            f_candidate = smooth(candidate.ravel())[0]
            if f_candidate <= f_y + (g_y * diff).sum() + (diff**2).sum() / (2 * step) + 1e-12:
                break
            step *= 0.5
        t_next = 0.5 * (1 + np.sqrt(1 + 4 * t_k**2))
        momentum = candidate + ((t_k - 1) / t_next) * (candidate - L)
        current = f_candidate + lam * np.linalg.norm(candidate, axis=0).sum()
        if current > previous:  # restart the momentum when the objective goes up
            momentum, t_next = candidate.copy(), 1.0
        L, t_k = candidate, t_next
        if abs(previous - current) <= tol * max(abs(previous), 1.0):
            return L.ravel(), iteration, True
        previous = current
        step *= 1.2  # let the step grow again after backtracking
    return L.ravel(), max_iter, False


def neighbour_classes(y: np.ndarray, k: int, method: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(classes, index of each label, class sizes); ValueError unless every class has k + 1 members.

    Each point needs k same-class target neighbours besides itself, and at least two classes
    are needed for impostors.
    """
    classes, y_idx, counts = np.unique(y, return_inverse=True, return_counts=True)
    if len(classes) < 2:
        raise ValueError(f"{method} needs at least two classes; y has only {classes.tolist()}")
    small = [(cls, int(cnt)) for cls, cnt in zip(classes, counts, strict=True) if cnt < k + 1]
    if small:
        cls, cnt = small[0]
        label = cls.item() if isinstance(cls, np.generic) else cls
        raise ValueError(f"class {label!r} has {cnt} members; k={k} target neighbours need at least {k + 1}")
    return classes, y_idx, counts


def nonzero_columns(components: np.ndarray, zero_tol: float) -> np.ndarray:
    """(D,) bool: columns of a (d, D) transform whose l2 norm is at least ``zero_tol`` times the largest."""
    magnitudes = np.linalg.norm(components, axis=0)
    top = magnitudes.max()
    return magnitudes >= zero_tol * top if top > 0 else np.zeros_like(magnitudes, bool)


class LinearTransformMixin:
    """``transform``, ``column_magnitudes`` and ``nonzero_columns`` of a fitted linear map ``components_`` (d × D)."""

    def transform(self, X):
        """Project (N, D) data to (N, d): ``X Lᵀ``."""
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        return X @ self.components_.T

    def column_magnitudes(self) -> np.ndarray:
        """(D,) l2 norm of each column of L: the importance of each input feature (§3.e)."""
        check_is_fitted(self)
        return np.linalg.norm(self.components_, axis=0)

    def nonzero_columns(self) -> np.ndarray:
        """(D,) bool: columns whose norm is at least ``zero_tol`` times the largest."""
        check_is_fitted(self)
        return nonzero_columns(self.components_, self.zero_tol)


class RLMCA(LinearTransformMixin, TransformerMixin, BaseEstimator):
    """Regularised, balanced Large Margin Component Analysis (thesis eq. 42).

    Parameters
    ----------
    n_components : int, default=3
        d, the projection dimension; None keeps D ("LMCA-OD").
    k : int, default=3
        Target neighbours per point (and the k of the kNN classifier used with it).
    c : float, default=1.0
        Weight of the impostor term.
    lam : float, default=0.0
        λ, the l1/l2 column penalty (0 gives LMCA).
    balanced : bool, default=True
        Class weights w_i = N / N_{y_i} (eq. 13).
    init : {'random', 'pca'} or ndarray of shape (d, D), default='random'
    loss : {'smooth_hinge', 'hinge'}, default='smooth_hinge'
    max_iter : int, default=500
    tol : float, default=1e-6
        L-BFGS gradient tolerance (λ = 0); relative objective change (λ > 0, proximal gradient).
    zero_tol : float, default=1e-3
        A column is zero when its norm is below ``zero_tol`` times the largest one.
    random_state : int, RandomState or None

    Attributes
    ----------
    components_ : (d, D) the learned L. n_iter_, converged_, loss_ : optimiser outcome.
    """

    _parameter_constraints: dict = {
        "n_components": [Interval(Integral, 1, None, closed="left"), None],
        "k": [Interval(Integral, 1, None, closed="left")],
        "c": [Interval(Real, 0, None, closed="left")],
        "lam": [Interval(Real, 0, None, closed="left")],
        "balanced": ["boolean"],
        "init": [StrOptions({"random", "pca"}), np.ndarray],
        "loss": [StrOptions(set(LOSSES))],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0, None, closed="left")],
        "zero_tol": [Interval(Real, 0, 1, closed="both")],
        "random_state": ["random_state"],
    }

    def __init__(self, n_components=3, *, k=3, c=1.0, lam=0.0, balanced=True, init="random",
                 loss="smooth_hinge", max_iter=500, tol=1e-6, zero_tol=1e-3, random_state=None):  # fmt: skip
        self.n_components = n_components
        self.k = k
        self.c = c
        self.lam = lam
        self.balanced = balanced
        self.init = init
        self.loss = loss
        self.max_iter = max_iter
        self.tol = tol
        self.zero_tol = zero_tol
        self.random_state = random_state

    def _initial(self, X: np.ndarray, d: int, rng) -> np.ndarray:
        dim = X.shape[1]
        if isinstance(self.init, np.ndarray):
            if self.init.shape != (d, dim):
                raise ValueError(f"init has shape {self.init.shape}; expected ({d}, {dim})")
            return self.init.astype(float).copy()
        if self.init == "pca":
            return PCA(n_components=d, random_state=rng).fit(X).components_ if d <= min(X.shape) else np.eye(d, dim)
        return rng.standard_normal((d, dim)) / np.sqrt(dim)

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        """Learn L from (N, D) data X and labels y."""
        X, y = validate_data(self, X, y, ensure_min_samples=2, dtype=np.float64)
        n, dim = X.shape
        d = dim if self.n_components is None else self.n_components
        if d > dim:
            raise ValueError(f"n_components ({d}) cannot be greater than the number of features ({dim})")
        classes, y_idx, counts = neighbour_classes(y, self.k, "RLMCA")
        rng = check_random_state(self.random_state)
        targets = target_neighbours(X, y_idx, self.k)
        impostors = y_idx[:, None] != y_idx[None, :]
        weights = (n / counts[y_idx]) if self.balanced else np.ones(n)
        L0 = self._initial(X, d, rng)
        smooth = (X, targets, impostors, weights, float(self.c), 0.0, d, self.loss)
        if self.lam == 0:
            result = minimize(rlmca_loss_grad, L0.ravel(), args=smooth, jac=True, method="L-BFGS-B",
                              options={"maxiter": self.max_iter, "gtol": self.tol})  # fmt: skip
            L, self.n_iter_, self.converged_, message = result.x, int(result.nit), bool(result.success), result.message
        else:
            L, self.n_iter_, self.converged_ = proximal_gradient(
                lambda flat: rlmca_loss_grad(flat, *smooth), L0, float(self.lam), self.max_iter, self.tol
            )
            message = "relative objective change above tol"
        self.components_ = L.reshape(d, dim)
        self.loss_ = float(
            rlmca_loss_grad(L.ravel(), X, targets, impostors, weights, float(self.c), float(self.lam), d, self.loss)[0]
        )
        if not self.converged_:
            warnings.warn(
                f"RLMCA did not converge in {self.max_iter} iterations: {message}", ConvergenceWarning, stacklevel=2
            )
        self.classes_ = classes
        return self


def rlmca_knn(**params) -> Pipeline:
    """RLMCA followed by a kNN classifier with the same k (thesis §4.e.3)."""
    k = params.get("k", 3)
    return Pipeline([("rlmca", RLMCA(**params)), ("knn", KNeighborsClassifier(n_neighbors=k))])
