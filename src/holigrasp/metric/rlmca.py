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
  proximal gradient with Barzilai–Borwein steps (SpaRSA, :func:`proximal_gradient`) instead: a
  gradient step on the smooth part, then the proximal map of λ Σ‖L_m‖, which scales column m
  by max(0, 1 − tλ/‖L_m‖) and so sets irrelevant columns exactly to zero (compiled in
  :mod:`holigrasp.metric.rlmca_prox`, the same iterates bit for bit). The full gradient of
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
from sklearn.base import BaseEstimator, ClassNamePrefixFeaturesOutMixin, TransformerMixin, _fit_context
from sklearn.decomposition import PCA
from sklearn.exceptions import ConvergenceWarning
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import Pipeline
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from holigrasp.lbfgsb import minimize_lbfgsb
from holigrasp.metric.kernels import margin_loss_grad
from holigrasp.metric.rlmca_prox import SUFFICIENT_DECREASE, proximal_margin
from holigrasp.numpy_exact import AVAILABLE as NUMPY_BLAS_REACHABLE
from holigrasp.numpy_exact import DGEMM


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


def target_neighbours(X: np.ndarray, y: np.ndarray, k: int, groups: np.ndarray | None = None) -> np.ndarray:
    """(N, k) indices of each point's k nearest same-class points in the input space, nearest first.

    With ``groups``, same-class points of *other* groups come first (nearest first), and points
    of the point's own group only fill the slots that other groups cannot. The k chosen are
    ordered by distance, then index; among points tied at the k-th distance, which are chosen is
    ``np.argpartition``'s (deterministic) choice. ValueError if a class has k members or fewer.
    """
    y = np.asarray(y)
    labels, counts = np.unique(y, return_counts=True)
    if (counts <= k).any():
        small = int(np.argmax(counts <= k))
        raise too_small(labels[small], int(counts[small]), k)
    out = np.empty((len(y), k), dtype=np.intp)
    for label in labels:  # one class at a time: its own distances only
        rows = np.flatnonzero(y == label)
        dist = squared_distances(X[rows])
        if groups is not None:  # own-group candidates rank after every other-group one
            own = np.asarray(groups)[rows]
            dist[own[:, None] == own[None, :]] += dist.max() + 1.0
        np.fill_diagonal(dist, np.inf)
        nearest = np.argpartition(dist, k - 1, axis=1)[:, :k]
        local = np.arange(len(rows))[:, None]
        order = np.lexsort((nearest, dist[local, nearest]), axis=1)  # rows ascending: local order is index order
        out[rows] = rows[nearest[local, order]]
    return out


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
    labels: np.ndarray,
    weights: np.ndarray,
    c: float,
    lam: float,
    n_components: int,
    loss: str = "smooth_hinge",
) -> tuple[float, np.ndarray]:
    """Objective eq. 42 and its gradient eq. 11 + eq. 16 with respect to ``L`` (flattened, d × D).

    Parameters
    ----------
    X : (N, D) training data. targets : (N, k) target neighbours. labels : (N,) class indices
    (y_il = 1 where they differ). weights : (N,) w_i. c, lam : impostor weight and column penalty.

    The data terms go through the compiled kernel :func:`holigrasp.metric.kernels.margin_loss_grad`
    (value and ∂/∂Z of the projected points Z = X Lᵀ; ∂/∂L = (∂/∂Z)ᵀ X).
    """
    L = flat_L.reshape(n_components, X.shape[1])
    value, grad_z = margin_loss_grad((L @ X.T).T, targets, labels, weights, 1.0, c, loss)  # Z = X Lᵀ, the faster GEMM
    grad = grad_z.T @ X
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


PROX_MEMORY = 5  # values the non-monotone line search compares with


def proximal_gradient(smooth, L0: np.ndarray, lam: float, max_iter: int, tol: float,
                      memory: int = PROX_MEMORY) -> tuple[np.ndarray, int, bool, float]:  # fmt: skip
    """Proximal gradient with Barzilai–Borwein steps (SpaRSA) for ``f(L) + lam Σ‖L_m‖``; ``smooth(flat) -> (f, ∇f)``.

    Each iteration takes the step ``prox(L − t ∇f(L), t·lam)`` with t the BB step ``sᵀs / sᵀy``
    of the last move, accepted when the objective lies below the largest of the last ``memory``
    values minus ``‖ΔL‖² / 2t`` (a non-monotone line search; Wright, Nowak & Figueiredo 2009),
    otherwise halved. The accepted point's value and gradient serve the next step, so an
    iteration costs one evaluation when its first step is accepted (FISTA's backtracking needs
    two or three). Stops when an accepted step lowers the objective by less than ``tol``
    (relative). Returns the best point seen (flat), the iterations, whether it converged and the
    objective at that point.

    :meth:`RLMCA.fit` runs its compiled twin :func:`holigrasp.metric.rlmca_prox.proximal_margin`, whose
    iterates are this loop's bit for bit, when NumPy's BLAS is reachable from numba and d, D ≥ 2;
    this loop serves the other cases and is the reference the tests compare the twin with.
    """
    shape = L0.shape

    def penalty(L):
        return lam * np.linalg.norm(L, axis=0).sum()

    L = L0.copy()
    f, g = smooth(L.ravel())
    g = g.reshape(shape)
    current = f + penalty(L)
    history = [current]
    best, best_value = L, current
    step = 1.0 / max(np.linalg.norm(g), 1e-12)
    for iteration in range(1, max_iter + 1):
        reference = max(history[-memory:])
        while True:
            candidate = column_shrink(L - step * g, step * lam)
            f_new, g_new = smooth(candidate.ravel())
            value = f_new + penalty(candidate)
            move = candidate - L
            if value <= reference - SUFFICIENT_DECREASE * (move**2).sum() / (2 * step) or step < 1e-20:
                break
            step *= 0.5
        g_new = g_new.reshape(shape)
        s_dot_y = float((move * (g_new - g)).sum())
        step = float((move**2).sum()) / s_dot_y if s_dot_y > 1e-30 else step * 2.0
        decrease = current - value
        L, g, current = candidate, g_new, value
        history.append(value)
        if value < best_value:
            best, best_value = L, value
        if 0 <= decrease <= tol * max(abs(value), 1.0):
            return best.ravel(), iteration, True, best_value
    return best.ravel(), max_iter, False, best_value


def too_small(label, count: int, k: int) -> ValueError:
    """The error for a class with too few members to have k target neighbours besides each point."""
    label = label.item() if isinstance(label, np.generic) else label
    return ValueError(f"class {label!r} has {count} members; k={k} target neighbours need at least {k + 1}")


def neighbour_classes(y: np.ndarray, k: int, method: str, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(classes, index of each label, class sizes); ValueError unless every class has k + 1 members.

    Each point needs k same-class target neighbours besides itself, and at least two classes
    are needed for impostors. The errors name the data's shape (scikit-learn's estimator checks
    expect a one-feature X to be named as such when a fit refuses it).
    """
    shape = f"X has {X.shape[0]} samples of {X.shape[1]} feature(s)"
    classes, y_idx, counts = np.unique(y, return_inverse=True, return_counts=True)
    if len(classes) < 2:
        raise ValueError(f"{method} needs at least two classes; y has only {classes.tolist()} ({shape})")
    small = [(cls, int(cnt)) for cls, cnt in zip(classes, counts, strict=True) if cnt < k + 1]
    if small:
        raise ValueError(f"{too_small(*small[0], k)} ({shape})")
    return classes, y_idx, counts


def warn_if_constant(X: np.ndarray, method: str, outcome: str) -> None:
    """A UserWarning when every column of X is constant: no metric can separate anything, ``outcome`` says what
    the fit returns instead."""
    if np.ptp(X, axis=0).max() == 0:
        warnings.warn(f"{method}: every feature of X is constant, so the data carry no distances; {outcome}",
                      UserWarning, stacklevel=3)  # fmt: skip


def nonzero_columns(components: np.ndarray, zero_tol: float) -> np.ndarray:
    """(D,) bool: columns of a (d, D) transform whose l2 norm is at least ``zero_tol`` times the largest."""
    magnitudes = np.linalg.norm(components, axis=0)
    top = magnitudes.max()
    return magnitudes >= zero_tol * top if top > 0 else np.zeros_like(magnitudes, bool)


def _checked_targets(targets, y_idx: np.ndarray, k: int) -> np.ndarray:
    """``targets`` as an (N, k) int array; ValueError unless each row lists k other points of its own class."""
    targets = np.asarray(targets)
    n = len(y_idx)
    if targets.shape != (n, k) or not np.issubdtype(targets.dtype, np.integer):
        raise ValueError(f"targets must be an ({n}, {k}) integer array; got {targets.dtype} {targets.shape}")
    if targets.min() < 0 or targets.max() >= n:
        raise ValueError(f"targets index outside 0 … {n - 1}")
    rows = np.arange(n)[:, None]
    if (targets == rows).any() or (y_idx[targets] != y_idx[:, None]).any():
        raise ValueError("every target neighbour must be another point of the same class")
    return targets


class LinearTransformMixin(ClassNamePrefixFeaturesOutMixin, TransformerMixin):
    """``transform``, ``column_magnitudes`` and ``nonzero_columns`` of a fitted linear map ``components_`` (d × D).

    Supervised, as scikit-learn's NCA: y is required (``fit(X, None)`` says so); the output
    features are named ``<class name>0`` … (``get_feature_names_out``, ``set_output``).
    """

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        return tags

    @property
    def _n_features_out(self) -> int:
        return self.components_.shape[0]

    def transform(self, X):
        """Project (N, D) data to (N, d): ``X Lᵀ``.

        A non-empty, finite float64 ndarray of the fitted width, given to an estimator fitted without
        feature names, is what scikit-learn's validation would pass through unchanged, so it goes straight
        to the product: the protocols transform thousands of folds, and the validation took about fifty
        times as long as the product (160 against 3 µs on an affordance fold). Anything else is validated.
        """
        check_is_fitted(self)
        plain = (type(X) is np.ndarray and X.dtype == np.float64 and X.ndim == 2 and len(X) > 0
                 and X.shape[1] == self.n_features_in_ and not hasattr(self, "feature_names_in_")
                 and bool(np.isfinite(X).all()))  # fmt: skip
        if not plain:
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


class RLMCA(LinearTransformMixin, BaseEstimator):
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
    def fit(self, X, y, groups=None, targets=None):
        """Learn L from (N, D) data X and labels y.

        ``groups`` (N,), optional: the object each sample belongs to. Target neighbours are
        then taken from other groups where the class allows (:func:`target_neighbours`): many
        grasps of one object are near-duplicates in the input space, and targets among them
        would teach the metric to recognise objects rather than what the label means. The
        thesis takes the nearest same-class points whatever their object (``groups=None``).

        ``targets`` (N, k) int, optional: the target neighbours already found (what
        :func:`target_neighbours` gives on this X, y and groups), so that fits of several
        settings on the same data find them once; each must be another point of the same class.
        """
        X, y = validate_data(self, X, y, ensure_min_samples=2, dtype=np.float64)
        if groups is not None and len(groups) != len(y):
            raise ValueError(f"groups has {len(groups)} entries for {len(y)} samples")
        if groups is not None and targets is not None:
            raise ValueError("give groups or precomputed targets, not both")
        n, dim = X.shape
        d = dim if self.n_components is None else self.n_components
        if d > dim:
            raise ValueError(f"n_components ({d}) cannot be greater than X's {dim} feature(s)")
        classes, y_idx, counts = neighbour_classes(y, self.k, "RLMCA", X)
        warn_if_constant(X, "RLMCA", "the transform is its initial value")
        rng = check_random_state(self.random_state)
        targets = (
            target_neighbours(X, y_idx, self.k, groups) if targets is None else _checked_targets(targets, y_idx, self.k)
        )
        weights = (n / counts[y_idx]) if self.balanced else np.ones(n)
        L0 = self._initial(X, d, rng)
        smooth = (X, targets, y_idx, weights, float(self.c), 0.0, d, self.loss)
        message = "relative objective change above tol"  # the proximal gradient's; L-BFGS-B reports its own
        if self.lam == 0:
            result = minimize_lbfgsb(rlmca_loss_grad, L0.ravel(), smooth, maxiter=self.max_iter, gtol=self.tol)
            L, self.n_iter_, self.converged_, message = result.x, int(result.nit), bool(result.success), result.message
            loss = result.fun
        elif NUMPY_BLAS_REACHABLE and min(L0.shape) >= 2 and X.flags.c_contiguous:  # the same iterates, compiled
            L, self.n_iter_, self.converged_, loss = proximal_margin(
                L0, X, targets, y_idx, weights, self.c, self.lam, self.loss, self.max_iter, self.tol, PROX_MEMORY, DGEMM
            )
        else:
            L, self.n_iter_, self.converged_, loss = proximal_gradient(
                lambda flat: rlmca_loss_grad(flat, *smooth), L0, float(self.lam), self.max_iter, self.tol, PROX_MEMORY
            )
        self.components_ = L.reshape(d, dim)
        self.loss_ = float(loss)  # the optimiser's value at L (eq. 42 with the penalty), not evaluated again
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
