"""CGPLVM: simultaneous clustering and dimensionality reduction (thesis §3.k), scikit-learn style.

A sparse GP-LVM (MAP fit of the latent points X, the inducing inputs Z and the kernel and noise
hyper-parameters on Titsias' bound, :mod:`holigrasp.gplvm.bound`) with the diagonal
inducing-point prior of eq. 38 (precision ``beta``; ``beta = 0`` is the plain sparse GP-LVM,
the thesis's "GP-LVM" baseline).

Choices where the thesis is silent or ambiguous:

* Y is centred (the GP has a zero mean); scaling is left to the caller (a pipeline).
* Initialisation: X from PCA of Y scaled to unit variance per latent dimension (as GPy does;
  ``init="random"``: standard normal draws instead);
  Z a random subset of those points (``init_inducing="kmeans"``: their k-means centres); s² the mean
  variance of Y, ℓ = ``init_lengthscale`` (1),
  σ² = ``init_noise`` × s² (0.1; GPy starts σ² at 1, which on standardised data is 1 × s²). The fit
  is repeated from ``n_restarts`` draws of Z (and small jitter on X; with the k-means start, k-means on each
  restart's jittered X from its own seed) and the restart with the
  highest objective (bound + log priors) kept — the thesis notes the sensitivity to
  initialisation. L-BFGS-B (scipy's, :mod:`holigrasp.lbfgsb`) on the analytic gradient (:mod:`holigrasp.gplvm.bound`, compiled
  with numba); a parameter set whose Cholesky fails scores a very bad value so the line search backs off.
* The kernel: the ARD RBF by default; ``kernel`` adds a bias and / or an ARD linear term (the
  thesis names no kernel; Lawrence's FGPLVM builds its default from RBF, bias and white noise).
  The clusters are read from the RBF part alone, which measures how near two latent points lie: a
  bias adds one constant to every entry and a linear term grows with the distance from the origin.
  With the RBF alone this is the whole kernel.
  ``ard=False`` ties the RBF's lengthscales into one (the isotropic RBF, GPy's default).
* Cluster assignment (hard): each point to the inducing point its kernel row K_nM is largest
  for. Soft: per cluster the largest kernel value to its inducing points, normalised over the
  clusters (so the soft and hard assignments agree on the most likely cluster).
* Agglomerative merging (§3.k.2) of the inducing points that own training points, on their
  correlation in K_MM (the thesis says "according to the covariance matrix K_MN" for a
  correlation between inducing points; we read it as the inducing points' own kernel matrix),
  down to ``n_clusters``; inducing points that own none join the cluster they correlate with
  most. The thesis's rule — merge the most correlated pair, then the next, joining whatever
  clusters they already belong to — is single linkage (``linkage="single"``). It chains: on
  30 % of Iris or Wine it often left one giant cluster and singletons (AMI near 0 in half the
  fits), so the default is complete linkage, which merges two clusters only when all their
  inducing points correlate.
* New points: their latent positions maximise the predictive likelihood of the trained sparse GP
  (mean σ⁻² K_xM Σ K_MN Y, variance k(x,x) − K_xM K_MM⁻¹ K_Mx + K_xM Σ K_Mx + σ², eq. 29 with
  eq. 31–32), each started from the latent point of its nearest training point in data space;
  the model itself is not refitted. Each point is optimised on its own (a modified Newton method on
  the analytic Hessian, :mod:`holigrasp.gplvm.predictive`), so a point's position does not
  depend on the batch it came in: ``transform`` on a subset gives the subset's rows of the whole
  (scikit-learn's ``check_methods_subset_invariance``; one L-BFGS run over the joint vector did not).
* The latent prior p(X) of eq. 35–36: none by default (the uninformative prior of [138], which the
  thesis's GP-LVM follows); ``latent_precision`` α > 0 places x_n ~ N(0, α⁻¹ I) on the latent points
  (:mod:`holigrasp.gplvm.bound`), added to the objective.
* ``aic()`` is eq. 41 with the prior's log-likelihood: 2 q M − 2 log p(Z).
"""

from __future__ import annotations

import warnings
from numbers import Integral, Real

import numpy as np
from scipy.cluster import hierarchy
from scipy.linalg import cho_solve
from scipy.spatial.distance import squareform
from sklearn.base import BaseEstimator, ClusterMixin, TransformerMixin, _fit_context
from sklearn.cluster import KMeans
from sklearn.decomposition import PCA
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from holigrasp.gplvm.bound import Layout, kernel, negative_objective, objective_terms, rbf
from holigrasp.gplvm.predictive import newton_latent
from holigrasp.lbfgsb import minimize_lbfgsb

VANISHED = 1e-6  # an RBF part whose s² is below this share of the data's variance has left the model (fit warns)
KERNELS = ("rbf", "rbf+bias", "rbf+linear", "rbf+linear+bias")  # the ``kernel`` parameter's choices


def kernel_terms(name: str) -> tuple[bool, bool]:
    """(bias, linear): the optional terms a ``kernel`` name adds to the ARD RBF."""
    terms = name.split("+")
    return "bias" in terms, "linear" in terms


def stable_cholesky(A: np.ndarray, jitter: float) -> np.ndarray:
    """Lower Cholesky factor of a symmetric PSD matrix, adding jitter × mean diagonal × 10ᵏ (k = 0…6) if needed."""
    scale = float(np.mean(np.diag(A)))
    for k in range(7):
        try:
            return np.linalg.cholesky(A + (0.0 if k == 0 else jitter * scale * 10.0 ** (k - 1)) * np.eye(len(A)))
        except np.linalg.LinAlgError:
            continue
    raise np.linalg.LinAlgError(f"matrix of size {len(A)} is not positive definite even with jitter {jitter * 1e5:g}")


def merge_inducing(Kmm: np.ndarray, owners: np.ndarray, n_clusters: int, linkage: str = "complete") -> np.ndarray:
    """(M,) cluster of every inducing point after agglomerative merging (module docstring).

    The inducing points that own training points (``owners``: the inducing point of each
    training point) are merged hierarchically on the distance 1 − K_ij / √(K_ii K_jj) until
    ``n_clusters`` remain; the others join the cluster of their most correlated owning point.
    Clusters are numbered by their smallest inducing index, so the labelling is deterministic.
    """
    m = len(Kmm)
    occupied = np.unique(owners)
    root = np.sqrt(np.diag(Kmm))
    scale = np.outer(root, root)
    correlation = np.divide(Kmm, scale, out=np.zeros_like(Kmm), where=scale > 0)  # a vanished kernel: no correlation
    if len(occupied) > n_clusters:
        distance = np.clip(1.0 - correlation[np.ix_(occupied, occupied)], 0.0, None)
        np.fill_diagonal(distance, 0.0)
        tree = hierarchy.linkage(squareform(distance, checks=False), method=linkage)
        groups = hierarchy.fcluster(tree, n_clusters, criterion="maxclust")
    else:
        groups = np.arange(len(occupied))
    cluster = np.empty(m, dtype=np.int64)
    cluster[occupied] = groups
    for i in np.setdiff1d(np.arange(m), occupied):
        cluster[i] = groups[int(np.argmax(correlation[i, occupied]))]
    first = {}
    for g in cluster:
        first.setdefault(int(g), len(first))
    return np.array([first[int(g)] for g in cluster])


class CGPLVM(ClusterMixin, TransformerMixin, BaseEstimator):
    """Sparse GP-LVM with the diagonal inducing-point prior (thesis eq. 30–38).

    Parameters
    ----------
    n_clusters : int, default=3
    n_components : int, default=2
        q, the latent dimension.
    n_inducing : int, default=10
        M; at least ``n_clusters``.
    beta : float, default=1.0
        Precision of the clustering prior (0: plain sparse GP-LVM).
    prior : {'covariance', 'correlation'}, default='covariance'
        What eq. 38's D(Z) sums over K_MM's off-diagonal: the covariances (the thesis's formula) or the
        correlations k / s², which do not scale with the data (:mod:`holigrasp.gplvm.bound`). The
        ``uci_clustering`` stage uses the correlations, with β up to 100 (params.yaml; README gives the figures).
    latent_precision : float, default=0.0
        α of the latent prior x_n ~ N(0, α⁻¹ I) (eq. 36's p(X); 0: none, the uninformative prior).
    n_restarts : int, default=3
    max_iter : int, default=300
        L-BFGS iterations per restart of the fit, and at most as many Newton iterations in ``transform``.
    jitter : float, default=1e-6
        Added to K_MM's diagonal.
    linkage : {'complete', 'average', 'single'}, default='complete'
        How clusters of inducing points are merged ('single' is the thesis's literal rule).
    init : {'pca', 'random'}, default='pca'
        The latent points' start: PCA of Y scaled to unit variance, or standard normal draws.
    init_inducing : {'random', 'kmeans'}, default='random'
        The inducing inputs' start: a random subset of the latent start's points, or its k-means centres (M of them).
    init_lengthscale : float, default=1.0
        The kernel's starting lengthscale ℓ in every latent dimension (the latent start has unit variance).
    init_noise : float, default=0.1
        The starting noise variance σ² as a share of the kernel's starting variance s² (Y's mean variance).
    kernel : {'rbf', 'rbf+bias', 'rbf+linear', 'rbf+linear+bias'}, default='rbf'
        The GP's kernel: the ARD RBF, optionally plus a bias b and an ARD linear term Σ_j w_j x_j z_j
        (:func:`holigrasp.gplvm.bound.kernel`), both starting at 0.1 s² (per latent dimension for w).
    ard : bool, default=True
        One RBF lengthscale per latent dimension (automatic relevance determination); False: one shared
        lengthscale, the isotropic RBF (GPy's ``RBF`` without ``ARD``, the kernel its ``SparseGPLVM``
        builds when given none). ``lengthscales_`` has q entries either way.
    random_state : int, RandomState or None

    Attributes
    ----------
    latent_ (N, q), inducing_ (M, q), variance_, lengthscales_ (q,), noise_, bias_ (0 without the term),
    linear_ (q,; zeros without the term), objective_ (bound + both log
    priors), bound_, log_prior_ (log p(Z)), latent_log_prior_ (log p(X)), inducing_clusters_ (M,), labels_ (N,),
    mean_ (D,). ``labels_`` can hold fewer than ``n_clusters`` clusters (when the training points own the
    inducing points of fewer): fit warns then.
    """

    _parameter_constraints: dict = {
        "n_clusters": [Interval(Integral, 1, None, closed="left")],
        "n_components": [Interval(Integral, 1, None, closed="left")],
        "n_inducing": [Interval(Integral, 1, None, closed="left")],
        "beta": [Interval(Real, 0, None, closed="left")],
        "latent_precision": [Interval(Real, 0, None, closed="left")],
        "n_restarts": [Interval(Integral, 1, None, closed="left")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "jitter": [Interval(Real, 0, None, closed="left")],
        "linkage": [StrOptions({"complete", "average", "single"})],
        "init": [StrOptions({"pca", "random"})],
        "init_inducing": [StrOptions({"random", "kmeans"})],
        "prior": [StrOptions({"covariance", "correlation"})],
        "init_lengthscale": [Interval(Real, 0, None, closed="neither")],
        "init_noise": [Interval(Real, 0, None, closed="neither")],
        "kernel": [StrOptions(set(KERNELS))],
        "ard": ["boolean"],
        "random_state": ["random_state"],
    }

    def __init__(self, n_clusters=3, *, n_components=2, n_inducing=10, beta=1.0, prior="covariance", latent_precision=0.0, n_restarts=3,
                 max_iter=300, jitter=1e-6, linkage="complete", init="pca", init_inducing="random", init_lengthscale=1.0, init_noise=0.1,
                 kernel="rbf", ard=True, random_state=None):  # fmt: skip
        self.n_clusters = n_clusters
        self.n_components = n_components
        self.n_inducing = n_inducing
        self.beta = beta
        self.prior = prior
        self.latent_precision = latent_precision
        self.n_restarts = n_restarts
        self.max_iter = max_iter
        self.jitter = jitter
        self.linkage = linkage
        self.init = init
        self.init_inducing = init_inducing
        self.init_lengthscale = init_lengthscale
        self.init_noise = init_noise
        self.kernel = kernel
        self.ard = ard
        self.random_state = random_state

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, Y, y=None):
        """Fit latent points, inducing inputs and hyper-parameters to (N, D) data Y."""
        Y = validate_data(self, Y, dtype=np.float64, ensure_min_samples=2)
        n, dim = Y.shape
        q, m = self.n_components, self.n_inducing
        if m > n:
            raise ValueError(f"n_inducing ({m}) cannot exceed the number of samples ({n})")
        if self.n_clusters > m:
            raise ValueError(f"n_clusters ({self.n_clusters}) cannot exceed n_inducing ({m})")
        if q > dim:
            raise ValueError(f"n_components ({q}) cannot exceed the number of features ({dim})")
        rng = check_random_state(self.random_state)
        self.mean_ = Y.mean(0)
        Yc = Y - self.mean_
        if self.init == "pca":
            X0 = PCA(n_components=q, random_state=rng).fit_transform(Yc)
            X0 = X0 / np.where(X0.std(0) > 0, X0.std(0), 1.0)
        else:
            X0 = rng.standard_normal((n, q))
        variance = float(max(Yc.var(0).mean(), 1e-12))
        bias, linear = kernel_terms(self.kernel)
        layout = Layout(n, m, q, bias, linear, self.ard)
        args = (Yc, layout, self.beta, self.latent_precision, self.jitter, self.prior == "correlation")
        extra_start = {"log_bias": np.log(0.1 * variance) if bias else None,
                       "log_linear": np.full(q, np.log(0.1 * variance)) if linear else None}  # fmt: skip
        best = None
        for restart in range(self.n_restarts):
            X_init = X0 + (0.0 if restart == 0 else 0.05) * rng.standard_normal(X0.shape)
            if self.init_inducing == "kmeans":
                Z_init = KMeans(m, n_init=10, random_state=rng.randint(2**31)).fit(X_init).cluster_centers_
            else:
                Z_init = X_init[rng.choice(n, size=m, replace=False)] + 1e-3 * rng.standard_normal((m, q))
            theta0 = Layout.pack(X_init, Z_init, np.log(variance), np.full(layout.lengthscales, np.log(self.init_lengthscale)),
                                 np.log(self.init_noise * variance), **extra_start)  # fmt: skip
            result = minimize_lbfgsb(negative_objective, theta0, args, maxiter=self.max_iter)
            if best is None or result.fun < best.fun:
                best = result
        X, Z, log_var, log_ell, log_noise, log_bias, log_linear = layout.unpack(best.x)
        self.latent_, self.inducing_ = np.array(X), np.array(Z)
        with np.errstate(over="ignore"):  # ℓ = ∞: ARD switched that latent dimension off (the kernel ignores it)
            self.variance_, self.lengthscales_, self.noise_ = (
                float(np.exp(log_var)),
                np.broadcast_to(np.exp(log_ell), (q,)).copy(),
                float(np.exp(log_noise)),
            )
        self.bias_ = float(np.exp(log_bias)) if bias else 0.0
        self.linear_ = np.exp(log_linear) if linear else np.zeros(q)
        self.bound_, self.log_prior_, self.latent_log_prior_ = objective_terms(best.x, *args)
        self.objective_ = self.bound_ + self.log_prior_ + self.latent_log_prior_
        self.n_iter_ = int(best.nit)
        self._train = Yc
        Kmm = self._proximity(self.inducing_, self.inducing_)
        owners = self._proximity(self.latent_, self.inducing_).argmax(1)
        self.inducing_clusters_ = merge_inducing(Kmm, owners, self.n_clusters, self.linkage)
        self.labels_ = self.inducing_clusters_[owners]
        if self.variance_ < VANISHED * variance:
            rest = f"the kernel's {self.kernel[4:]} term" if self.kernel != "rbf" else "the noise"
            warnings.warn(f"CGPLVM's RBF part vanished (s² = {self.variance_:.1e} against the data's variance "
                          f"{variance:.1e}): {rest} explains the data, and the clusters, "
                          "read from the RBF part, are not meaningful", UserWarning, stacklevel=2)  # fmt: skip
        found = len(np.unique(self.labels_))
        if found < self.n_clusters:
            warnings.warn(f"CGPLVM found {found} of the {self.n_clusters} clusters asked for: the training points "
                          f"fall on the inducing points of {found} (scale the data, or fit more inducing points)",
                          UserWarning, stacklevel=2)  # fmt: skip
        return self

    def _terms(self) -> tuple[float | None, np.ndarray | None]:
        """(log b, log w) of the fitted kernel's optional terms, None for a term it does not have."""
        bias, linear = kernel_terms(self.kernel)
        return (np.log(self.bias_) if bias else None), (np.log(self.linear_) if linear else None)

    def _kernel(self, A, B) -> np.ndarray:
        """The fitted GP's kernel matrix (with its optional terms): the predictive distribution's."""
        return kernel(A, B, np.log(self.variance_), np.log(self.lengthscales_), *self._terms())

    def _proximity(self, A, B) -> np.ndarray:
        """The fitted kernel's RBF part: what the clusters are read from (module docstring)."""
        return rbf(A, B, np.log(self.variance_), np.log(self.lengthscales_))

    def transform(self, Y):
        """(N, q) latent positions of new data under the trained model (module docstring)."""
        check_is_fitted(self)
        Y = validate_data(self, Y, reset=False, dtype=np.float64)
        Yc = Y - self.mean_
        nearest = ((Yc[:, None, :] - self._train[None, :, :]) ** 2).sum(2).argmin(1)
        Z, noise = self.inducing_, self.noise_
        Kmm = self._kernel(Z, Z) + self.jitter * np.eye(len(Z))
        Kmn = self._kernel(Z, self.latent_)
        Sigma_inv = Kmm + Kmn @ Kmn.T / noise
        L_sigma = stable_cholesky(Sigma_inv, self.jitter)
        weights = cho_solve((L_sigma, True), Kmn @ self._train) / noise
        return newton_latent(self.latent_[nearest], Yc, Z, weights, stable_cholesky(Kmm, self.jitter), L_sigma,
                             self.variance_, self.lengthscales_, noise, self.bias_, self.linear_, self.max_iter)  # fmt: skip

    def predict_latent(self, latent) -> np.ndarray:
        """Hard cluster labels of (N, q) latent points."""
        return self.inducing_clusters_[self._proximity(np.asarray(latent, float), self.inducing_).argmax(1)]

    def predict_proba_latent(self, latent) -> np.ndarray:
        """(N, n_clusters) soft assignment of latent points: per cluster, the largest kernel value between the
        point and the cluster's inducing points, normalised over clusters (its argmax is the hard label)."""
        K = self._proximity(np.asarray(latent, float), self.inducing_)
        out = np.stack([K[:, self.inducing_clusters_ == c].max(1) for c in range(self.inducing_clusters_.max() + 1)], 1)
        return out / np.maximum(out.sum(1, keepdims=True), 1e-300)

    def predict(self, Y):
        """Hard cluster labels of new data (latent positions by :meth:`transform`)."""
        return self.predict_latent(self.transform(Y))

    def predict_proba(self, Y):
        """Soft cluster assignment of new data."""
        return self.predict_proba_latent(self.transform(Y))

    def aic(self) -> float:
        """Eq. 41: 2 q M − 2 log p(Z) (the prior's log-likelihood; the bound would drown it)."""
        check_is_fitted(self)
        return 2.0 * self.n_components * self.n_inducing - 2.0 * self.log_prior_
