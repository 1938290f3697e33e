"""The sparse GP-LVM bound, its analytic gradient, the priors and CGPLVM against GPy, finite differences and toy data."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.stats import multivariate_normal
from sklearn.metrics import adjusted_mutual_info_score

from holigrasp.gplvm.bound import FAILED, Layout, negative_objective, objective_terms, rbf
from holigrasp.gplvm.cgplvm import CGPLVM, kernel_terms, merge_inducing, stable_cholesky
from holigrasp.gplvm.predictive import point_derivatives

pytestmark = pytest.mark.unit


def blobs(seed=0, per=25, dim=5):
    rng = np.random.default_rng(seed)
    centres = np.array([[4.0, 0, 0, 0, 0], [0, 4.0, 0, 0, 0], [0, 0, 4.0, 0, 0]])[:, :dim]
    y = np.repeat(np.arange(3), per)
    return centres[y] + rng.normal(0, 0.5, size=(len(y), dim)), y


def central_differences(fun, theta, *args, eps=1e-6):
    """The gradient of ``fun(theta, *args)[0]`` by central differences, one coordinate at a time."""
    return np.array([
        (float(fun(theta + eps * e, *args)[0]) - float(fun(theta - eps * e, *args)[0])) / (2 * eps)
        for e in np.eye(len(theta))
    ])  # fmt: skip


@pytest.mark.parametrize(("beta", "alpha", "correlation"), [(0.0, 0.0, False), (2.5, 0.0, False), (0.0, 0.7, False),
                                                           (2.5, 0.0, True)])  # fmt: skip
def test_gradient_matches_finite_differences(beta, alpha, correlation):
    rng = np.random.default_rng(0)
    n, m, q, d = 12, 4, 2, 3
    Y = rng.normal(size=(n, d))
    theta = Layout.pack(rng.normal(size=(n, q)), rng.normal(size=(m, q)), 0.3, np.array([0.1, -0.2]), -1.0)
    layout = Layout(n, m, q)
    _, grad = negative_objective(theta, Y, layout, beta, alpha, 1e-6, correlation)
    numeric = central_differences(negative_objective, theta, Y, layout, beta, alpha, 1e-6, correlation)
    assert np.linalg.norm(numeric - np.asarray(grad)) / np.linalg.norm(numeric) < 1e-5


@pytest.mark.parametrize("kernel", ["rbf+bias", "rbf+linear", "rbf+linear+bias"])
def test_gradient_matches_finite_differences_with_the_optional_kernel_terms(kernel):
    rng = np.random.default_rng(1)
    n, m, q, d = 12, 4, 2, 3
    bias, linear = kernel_terms(kernel)
    Y = rng.normal(size=(n, d))
    theta = Layout.pack(rng.normal(size=(n, q)), rng.normal(size=(m, q)), 0.3, np.array([0.1, -0.2]), -1.0,
                        -0.5 if bias else None, np.array([-0.3, 0.2]) if linear else None)  # fmt: skip
    layout = Layout(n, m, q, bias, linear)
    _, grad = negative_objective(theta, Y, layout, 1.5, 0.7, 1e-6)
    numeric = central_differences(negative_objective, theta, Y, layout, 1.5, 0.7, 1e-6)
    assert len(theta) == n * q + m * q + 2 + q + bias + q * linear
    assert np.linalg.norm(numeric - np.asarray(grad)) / np.linalg.norm(numeric) < 1e-5


def test_isotropic_gradient_matches_finite_differences_and_ties_the_lengthscales():
    """ard=False: one log ℓ in the vector, its derivative the sum of the ARD objective's over the q lengthscales."""
    rng = np.random.default_rng(3)
    n, m, q, d = 12, 4, 2, 3
    Y = rng.normal(size=(n, d))
    X, Z = rng.normal(size=(n, q)), rng.normal(size=(m, q))
    theta = Layout.pack(X, Z, 0.3, np.array([0.1]), -1.0)
    layout = Layout(n, m, q, ard=False)
    value, grad = negative_objective(theta, Y, layout, 1.5, 0.0, 1e-6)
    numeric = central_differences(negative_objective, theta, Y, layout, 1.5, 0.0, 1e-6)
    assert len(theta) == layout.size == n * q + m * q + 3
    assert np.linalg.norm(numeric - np.asarray(grad)) / np.linalg.norm(numeric) < 1e-5
    ard_value, ard_grad = negative_objective(Layout.pack(X, Z, 0.3, np.full(q, 0.1), -1.0), Y, Layout(n, m, q), 1.5)
    start = n * q + m * q + 1
    assert float(value) == pytest.approx(float(ard_value), rel=1e-12)
    assert float(grad[start]) == pytest.approx(float(np.sum(ard_grad[start : start + q])), rel=1e-9)


def test_an_isotropic_fit_keeps_one_lengthscale_and_finds_the_clusters():
    Y, y = blobs()
    model = CGPLVM(3, n_inducing=3, n_restarts=1, ard=False, random_state=0).fit(Y)
    ard = CGPLVM(3, n_inducing=3, n_restarts=1, random_state=0).fit(Y)
    assert model.lengthscales_.shape == (2,) and model.lengthscales_[0] == model.lengthscales_[1]
    assert ard.lengthscales_[0] != ard.lengthscales_[1]
    assert adjusted_mutual_info_score(y, model.labels_) > 0.9
    assert adjusted_mutual_info_score(y[::5], model.predict(Y[::5])) > 0.9


@pytest.mark.parametrize("ard", [True, False])
@pytest.mark.parametrize("kernel", ["rbf", "rbf+bias", "rbf+linear", "rbf+linear+bias"])
def test_the_layout_unpacks_what_it_packed(kernel, ard):
    rng = np.random.default_rng(2)
    n, m, q = 5, 3, 2
    bias, linear = kernel_terms(kernel)
    parts = (rng.normal(size=(n, q)), rng.normal(size=(m, q)), 0.3, rng.normal(size=q if ard else 1), -1.0,
             0.7 if bias else None, rng.normal(size=q) if linear else None)  # fmt: skip
    theta = Layout.pack(*parts)
    layout = Layout(n, m, q, bias, linear, ard)
    assert len(theta) == layout.size
    for got, want in zip(layout.unpack(theta), parts, strict=True):
        assert (got is None) == (want is None)
        if want is not None:
            np.testing.assert_array_equal(got, want)


def test_a_vanished_rbf_part_is_named_and_merging_survives_a_zero_kernel():
    """On well-separated blobs a linear term explains the data and the fit switches the RBF part off
    (s² below a millionth of the data's variance): the clusters, read from the RBF part, mean nothing, and fit says so."""
    Y, _ = blobs()
    with pytest.warns(UserWarning, match="RBF part vanished"):
        CGPLVM(3, n_inducing=6, beta=1.0, n_restarts=1, kernel="rbf+linear+bias", random_state=0).fit(Y)
    # an all-zero K_MM (s² underflowed to 0): no 0/0 correlations reach the linkage, which refused them
    clusters = merge_inducing(np.zeros((4, 4)), np.arange(4), 2)
    assert clusters.shape == (4,) and set(clusters.tolist()) <= {0, 1}


def _gpy_model(GPy, rng, kernel_name: str, ard: bool = True):
    """(GPy SparseGPLVM at random parameters, our θ and layout at the same): 30 points, D = 4, q = 2, M = 6."""
    bias, linear = kernel_terms(kernel_name)
    Y = rng.normal(size=(30, 4))
    X, Z = rng.normal(size=(30, 2)), rng.normal(size=(6, 2))
    variance, lengthscales, noise = 0.5 + rng.uniform(), 0.5 + rng.uniform(size=2 if ard else 1), 0.1 + rng.uniform()
    b, weights = 0.1 + rng.uniform(), 0.2 + rng.uniform(size=2)
    kernel = GPy.kern.RBF(2, ARD=ard, variance=variance, lengthscale=lengthscales)
    if bias:
        kernel += GPy.kern.Bias(2, variance=b)
    if linear:
        kernel += GPy.kern.Linear(2, variances=weights, ARD=True)
    model = GPy.models.SparseGPLVM(Y, 2, X=X.copy(), kernel=kernel, num_inducing=6)
    model.Z[:] = Z
    model.likelihood.variance = noise
    theta = Layout.pack(X, Z, np.log(variance), np.log(lengthscales), np.log(noise),
                        np.log(b) if bias else None, np.log(weights) if linear else None)  # fmt: skip
    return model, Y, theta, Layout(30, 6, 2, bias, linear, ard)


@pytest.mark.parametrize(("kernel", "ard"), [("rbf", True), ("rbf", False), ("rbf+linear+bias", True)])
@pytest.mark.parametrize("seed", range(3))
def test_bound_and_its_gradient_equal_gpy_sparse_gplvm(seed, kernel, ard):
    """F and ∂F/∂(X, Z, s², ℓ, σ²[, b, w]) against GPy's ``log_likelihood()`` and its parameters' gradients (GPy
    differentiates with respect to the parameters, we in log space: ∂F/∂log p = p ∂F/∂p): the ARD RBF, the isotropic
    one against GPy's RBF without ARD, and RBF + Bias + ARD Linear, GPy's additive kernel."""
    GPy = pytest.importorskip("GPy")
    model, Y, theta, layout = _gpy_model(GPy, np.random.default_rng(seed + 10 * ard), kernel, ard)
    bound, log_pz, log_px = objective_terms(theta, Y, layout, jitter=1e-8)
    assert bound == pytest.approx(np.asarray(model.log_likelihood()).item(), rel=1e-9)
    assert log_pz == log_px == 0.0  # β = α = 0
    _, grad = negative_objective(theta, Y, layout, jitter=1e-8)
    X, Z, log_var, log_ell, log_noise, log_bias, log_linear = layout.unpack(-grad)
    parts = model.kern.parts if kernel != "rbf" else [model.kern]
    rbf_part = parts[0]
    np.testing.assert_allclose(X, model.X.gradient, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(Z, model.Z.gradient, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(log_var, np.asarray(rbf_part.variance) * rbf_part.variance.gradient, rtol=1e-6)
    np.testing.assert_allclose(log_ell, np.asarray(rbf_part.lengthscale) * rbf_part.lengthscale.gradient, rtol=1e-6)
    likelihood = model.likelihood.variance
    np.testing.assert_allclose(log_noise, np.asarray(likelihood) * likelihood.gradient, rtol=1e-6)
    if kernel != "rbf":
        bias_part, linear_part = parts[1], parts[2]
        np.testing.assert_allclose(log_bias, np.asarray(bias_part.variance) * bias_part.variance.gradient, rtol=1e-6)
        np.testing.assert_allclose(log_linear, np.asarray(linear_part.variances) * linear_part.variances.gradient,
                                   rtol=1e-6)  # fmt: skip
        rbf_only = Layout(30, 6, 2)
        assert abs(objective_terms(theta[: rbf_only.size], Y, rbf_only, jitter=1e-8)[0] - bound) > 1.0  # terms matter


def test_clustering_prior_is_eq_38():
    """log p(Z) = log N(√D(Z) | 0, β⁻¹) with D(Z) the off-diagonal sum of the RBF's K_MM, written out by brute force
    (with a bias and a linear term in the kernel, which the prior leaves out)."""
    rng = np.random.default_rng(1)
    n, m, q = 8, 5, 2
    Z = rng.normal(size=(m, q))
    K = np.asarray(rbf(Z, Z, np.log(1.5), np.log([0.7, 1.2])))
    brute = sum(
        1.5 * np.exp(-0.5 * (((Z[i] - Z[j]) / [0.7, 1.2]) ** 2).sum()) for i in range(m) for j in range(m) if i != j
    )
    assert K.diagonal() == pytest.approx([1.5] * m)
    assert K.sum() - np.trace(K) == pytest.approx(brute)
    theta = Layout.pack(rng.normal(size=(n, q)), Z, np.log(1.5), np.log([0.7, 1.2]), -1.0, -0.5, np.array([0.1, 0.2]))
    layout, Y = Layout(n, m, q, True, True), rng.normal(size=(n, 3))
    beta = 3.0
    expected = -0.5 * beta * brute + 0.5 * np.log(beta) - 0.5 * np.log(2 * np.pi)  # log N(sqrt(D) | 0, 1/beta)
    assert objective_terms(theta, Y, layout, beta)[1] == pytest.approx(expected, rel=1e-12)
    assert objective_terms(theta, Y, layout, 0.0)[1] == 0.0
    on_correlations = -0.5 * beta * brute / 1.5 + 0.5 * np.log(beta) - 0.5 * np.log(2 * np.pi)  # k / s², s² = 1.5
    assert objective_terms(theta, Y, layout, beta, correlation=True)[1] == pytest.approx(on_correlations, rel=1e-12)
    louder = Layout.pack(*layout.unpack(theta)[:2], np.log(15.0), np.log([0.7, 1.2]), -1.0, -0.5, np.array([0.1, 0.2]))
    assert objective_terms(louder, Y, layout, beta, correlation=True)[1] == pytest.approx(on_correlations, rel=1e-12)


def test_latent_prior_is_an_isotropic_gaussian_density():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(7, 3))
    alpha = 2.5
    expected = multivariate_normal(np.zeros(3), np.eye(3) / alpha).logpdf(X).sum()
    theta, layout = Layout.pack(X, rng.normal(size=(4, 3)), 0.0, np.zeros(3), -1.0), Layout(7, 4, 3)
    Y = rng.normal(size=(7, 2))
    assert objective_terms(theta, Y, layout, 0.0, alpha)[2] == pytest.approx(expected, rel=1e-12)
    assert objective_terms(theta, Y, layout, 0.0, 0.0)[2] == 0.0


def test_a_kernel_matrix_that_is_not_positive_definite_reads_as_a_failed_point():
    """Two inducing points on top of each other without jitter: K_MM is singular, the Cholesky factorisation fails,
    and the objective is the very bad value that makes L-BFGS-B's line search back off, with a zero gradient."""
    rng = np.random.default_rng(4)
    Z = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    theta, layout = Layout.pack(rng.normal(size=(6, 2)), Z, 0.0, np.zeros(2), -1.0), Layout(6, 3, 2)
    value, grad = negative_objective(theta, rng.normal(size=(6, 2)), layout, jitter=0.0)
    assert value == FAILED and not grad.any()
    assert np.isfinite(negative_objective(theta, rng.normal(size=(6, 2)), layout, jitter=1e-6)[0])


def test_the_negative_objective_is_minus_the_three_terms_and_a_non_finite_value_reads_as_failed():
    """The compiled value, −(F + log p(Z) + log p(X)), equals the three terms' sum negated to the last bit; with the
    noise variance overflowing (log σ² = 710, σ² = ∞) F is −∞, and the point reads as failed."""
    rng = np.random.default_rng(4)
    layout, Y = Layout(6, 3, 2), rng.normal(size=(6, 2))
    X, Z = rng.normal(size=(6, 2)), rng.normal(size=(3, 2))
    for log_noise in (-1.0, 705.0):
        theta = Layout.pack(X, Z, 0.0, np.zeros(2), log_noise)
        bound, log_pz, log_px = objective_terms(theta, Y, layout, 1.0, 0.3)
        value, grad = negative_objective(theta, Y, layout, 1.0, 0.3)
        assert value == -(bound + log_pz + log_px) and np.isfinite(grad).all() and grad.any()
    theta = Layout.pack(X, Z, 0.0, np.zeros(2), 710.0)
    assert objective_terms(theta, Y, layout, 1.0)[0] == -np.inf
    value, grad = negative_objective(theta, Y, layout, 1.0)
    assert value == FAILED and not grad.any()


def test_latent_prior_pulls_the_latent_points_towards_the_origin():
    Y, _ = blobs()
    free = CGPLVM(3, n_inducing=3, beta=0.0, n_restarts=1, random_state=0).fit(Y)
    held = CGPLVM(3, n_inducing=3, beta=0.0, latent_precision=10.0, n_restarts=1, random_state=0).fit(Y)
    assert free.latent_log_prior_ == 0.0
    assert np.sqrt((held.latent_**2).sum(1)).mean() < 0.5 * np.sqrt((free.latent_**2).sum(1)).mean()
    assert held.objective_ == pytest.approx(held.bound_ + held.log_prior_ + held.latent_log_prior_)


@pytest.mark.parametrize("linkage", ["complete", "average", "single"])
def test_merging_follows_the_inducing_correlations(linkage):
    """Inducing points 0-1 and 2-3 correlate strongly; 4 owns no point and sits next to 3."""
    Kmm = np.array([
        [1.0, 0.9, 0.1, 0.1, 0.0],
        [0.9, 1.0, 0.2, 0.1, 0.0],
        [0.1, 0.2, 1.0, 0.8, 0.3],
        [0.1, 0.1, 0.8, 1.0, 0.7],
        [0.0, 0.0, 0.3, 0.7, 1.0],
    ])  # fmt: skip
    owners = np.array([0, 0, 1, 2, 3, 3])
    assert merge_inducing(Kmm, owners, 2, linkage).tolist() == [0, 0, 1, 1, 1]
    assert merge_inducing(Kmm, owners, 4, linkage).tolist() == [0, 1, 2, 3, 3]


@pytest.mark.parametrize(("linkage", "chain", "bridge"), [("single", [0, 0, 0, 1], [0, 0, 0, 1]),
                                                         ("complete", [0, 0, 1, 1], [0, 0, 1, 1]),
                                                         ("average", [0, 0, 1, 1], [0, 0, 0, 1])])  # fmt: skip
def test_the_three_linkages_merge_differently(linkage, chain, bridge):
    """A chain 0-1-2-3 (single linkage follows it, complete and average do not), and a bridge: 2 correlates
    strongly with 0 but not with 0's partner 1 (average and single join 2 to {0, 1}, complete does not)."""
    chained = np.array([[1, 0.9, 0.1, 0.1], [0.9, 1, 0.85, 0.1], [0.1, 0.85, 1, 0.8], [0.1, 0.1, 0.8, 1]])
    bridged = np.array([[1, 0.95, 0.9, 0.1], [0.95, 1, 0.2, 0.1], [0.9, 0.2, 1, 0.5], [0.1, 0.1, 0.5, 1]])
    owners = np.arange(4)
    assert merge_inducing(chained, owners, 2, linkage).tolist() == chain
    assert merge_inducing(bridged, owners, 2, linkage).tolist() == bridge


@pytest.mark.parametrize("kernel", ["rbf", "rbf+bias"])
def test_cgplvm_recovers_separated_clusters_and_assigns_new_points(kernel):
    Y, y = blobs()
    model = CGPLVM(3, n_inducing=6, beta=1.0, n_restarts=2, kernel=kernel, random_state=0).fit(Y)
    assert adjusted_mutual_info_score(y, model.labels_) > 0.9
    assert model.latent_.shape == (75, 2) and model.inducing_.shape == (6, 2)
    Y_new, y_new = blobs(seed=1, per=10)
    assert adjusted_mutual_info_score(y_new, model.predict(Y_new)) > 0.9
    proba = model.predict_proba(Y_new)
    np.testing.assert_allclose(proba.sum(1), 1.0)
    np.testing.assert_array_equal(proba.argmax(1), model.predict(Y_new))
    # a training point's latent position is (near) where the model already put it
    np.testing.assert_allclose(model.transform(Y[:5]), model.latent_[:5], atol=0.2)
    assert model.aic() == pytest.approx(2 * 2 * 6 - 2 * model.log_prior_)


def test_a_random_start_starts_from_normal_draws_instead_of_pca(monkeypatch):
    """init="random": the optimiser starts from standard normal latent points, not PCA's (read back from
    the optimiser's first argument). Whether such a start finds the clusters is measured, not assumed
    (benchmarks/bench_gplvm_gap.py); on these blobs it does not, where the PCA start does."""
    import holigrasp.gplvm.cgplvm as module

    starts, original = [], module.minimize_lbfgsb
    monkeypatch.setattr(
        module, "minimize_lbfgsb", lambda fun, x0, *a, **kw: (starts.append(x0.copy()), original(fun, x0, *a, **kw))[1]
    )
    Y, y = blobs()
    fits = {init: CGPLVM(3, n_inducing=6, n_restarts=1, init=init, random_state=0).fit(Y) for init in ("pca", "random")}
    pca, random = (start[: 75 * 2].reshape(75, 2) for start in starts)
    assert abs(np.corrcoef(pca[:, 0], Y @ np.linalg.svd(Y - Y.mean(0))[2][0])[0, 1]) > 0.99  # PCA's first axis
    assert abs(random.std() - 1.0) < 0.2 and abs(np.corrcoef(random[:, 0], pca[:, 0])[0, 1]) < 0.4
    assert np.isfinite(fits["random"].objective_) and fits["random"].objective_ < fits["pca"].objective_
    assert adjusted_mutual_info_score(y, fits["pca"].labels_) > 0.9


def test_a_kmeans_start_puts_each_inducing_point_at_the_mean_of_its_cell(monkeypatch):
    """init_inducing="kmeans": Z starts at k-means centres of the latent start, which are Lloyd's fixed point (each
    centre the mean of the start's points nearest to it); the random start's Z is a jittered subset of those points."""
    import holigrasp.gplvm.cgplvm as module

    starts, original = [], module.minimize_lbfgsb
    monkeypatch.setattr(
        module, "minimize_lbfgsb", lambda fun, x0, *a, **kw: (starts.append(x0.copy()), original(fun, x0, *a, **kw))[1]
    )
    Y, y = blobs()
    fits = {
        z: CGPLVM(3, n_inducing=3, n_restarts=1, init_inducing=z, random_state=0).fit(Y) for z in ("random", "kmeans")
    }
    for start, kind in zip(starts, ("random", "kmeans"), strict=True):
        X, Z = start[: 75 * 2].reshape(75, 2), start[75 * 2 : 75 * 2 + 3 * 2].reshape(3, 2)
        cell = ((X[:, None] - Z[None]) ** 2).sum(2).argmin(1)
        means = np.array([X[cell == j].mean(0) for j in range(3)])
        nearest_point = np.sqrt(((Z[:, None] - X[None]) ** 2).sum(2)).min(1)
        if kind == "kmeans":
            np.testing.assert_allclose(Z, means, atol=1e-8)
        else:
            assert nearest_point.max() < 1e-2 and not np.allclose(Z, means, atol=1e-2)
    assert adjusted_mutual_info_score(y, fits["kmeans"].labels_) > 0.9


def test_a_fit_on_correlations_reports_the_correlation_prior_at_its_optimum():
    """prior="correlation": the fitted log p(Z) is eq. 38 on K_MM / s² at the fitted Z and ℓ (a brute-force sum),
    not the covariance prior's (which differs by the factor s², far from 1 on these blobs)."""
    Y, _ = blobs()
    beta = 3.0
    model = CGPLVM(3, n_inducing=5, beta=beta, prior="correlation", n_restarts=1, random_state=0).fit(Y)
    Z, ell = model.inducing_, model.lengthscales_
    pairs = sum(np.exp(-0.5 * (((Z[i] - Z[j]) / ell) ** 2).sum()) for i in range(5) for j in range(5) if i != j)
    expected = -0.5 * beta * pairs + 0.5 * np.log(beta / (2 * np.pi))
    assert model.log_prior_ == pytest.approx(expected, rel=1e-9)
    assert abs(model.variance_ - 1.0) > 0.5
    assert model.log_prior_ != pytest.approx(-0.5 * beta * model.variance_ * pairs + 0.5 * np.log(beta / (2 * np.pi)))


def test_the_prior_decorrelates_the_inducing_points():
    Y, _ = blobs(per=20)
    share = {}
    for beta in (0.0, 20.0):
        model = CGPLVM(3, n_inducing=6, beta=beta, n_restarts=1, random_state=0).fit(Y)
        K = np.asarray(rbf(model.inducing_, model.inducing_, np.log(model.variance_), np.log(model.lengthscales_)))
        share[beta] = (K.sum() - np.trace(K)) / np.trace(K)
    assert share[20.0] < 0.5 * share[0.0]


def test_on_the_whole_of_iris_the_bound_prefers_a_flat_kernel_that_leaves_a_cluster_empty_and_the_fit_says_so():
    """At β = 100 on unstandardised Iris (the report's latent figure; holigrasp.report.clustering_section.clusters_found)
    some single-restart fits keep three clusters and others find two: those have lengthscales several times the
    latent points' extent, their third inducing point the nearest of no point, a worse clustering prior (eq. 38)
    and yet the higher objective, so restarts keep them."""
    from holigrasp.datasets.uci import load

    Y, _ = load("iris")
    fits = {2: [], 3: []}
    for seed in range(10):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            model = CGPLVM(3, n_inducing=3, beta=100.0, prior="correlation", n_restarts=1,
                           random_state=np.random.RandomState([seed, 1])).fit(Y)  # fmt: skip
        found = len(np.unique(model.labels_))
        assert any("found 2 of the 3 clusters" in str(w.message) for w in caught) == (found == 2)
        fits[found].append(model)
    assert fits[2] and fits[3]
    for model in fits[2]:
        extent = np.ptp(model.latent_, axis=0)
        assert np.all(model.lengthscales_ > 3 * extent)  # the RBF part hardly varies across the latent points
        assert len(np.unique(model._proximity(model.latent_, model.inducing_).argmax(1))) == 2
    for model in fits[3]:
        assert model.lengthscales_.min() < np.ptp(model.latent_, axis=0).max()
    assert max(m.log_prior_ for m in fits[2]) < min(m.log_prior_ for m in fits[3])
    assert min(m.objective_ for m in fits[2]) > max(m.objective_ for m in fits[3])


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"n_inducing": 100}, "n_inducing \\(100\\) cannot exceed the number of samples"),
        ({"n_clusters": 8, "n_inducing": 6}, "n_clusters \\(8\\) cannot exceed n_inducing"),
        ({"n_components": 9}, "n_components \\(9\\) cannot exceed the number of features"),
        ({"beta": -1.0}, "beta"),
        ({"init": "kmeans"}, "init"),
        ({"latent_precision": -0.5}, "latent_precision"),
        ({"init_noise": 0.0}, "init_noise"),
        ({"init_lengthscale": -1.0}, "init_lengthscale"),
        ({"kernel": "matern"}, "kernel"),
        ({"ard": "yes"}, "ard"),
    ],
)
def test_bad_parameters_are_named(params, message):
    Y, _ = blobs(per=10)
    with pytest.raises(ValueError, match=message):
        CGPLVM(**{"n_clusters": 3, "n_inducing": 6, **params}).fit(Y)


def test_nan_is_refused():
    Y, _ = blobs(per=10)
    Y[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        CGPLVM(3, n_inducing=6).fit(Y)


def test_stable_cholesky_adds_jitter_only_when_needed():
    A = np.array([[2.0, 1.0], [1.0, 2.0]])
    np.testing.assert_allclose(stable_cholesky(A, 1e-6), np.linalg.cholesky(A))
    singular = np.ones((3, 3))  # rank 1: plain Cholesky fails
    L = stable_cholesky(singular, 1e-6)
    assert np.abs(L @ L.T - singular).max() < 1e-3


@pytest.mark.parametrize("kernel", ["rbf", "rbf+linear+bias"])
def test_transform_optimises_each_point_on_its_own_to_scipys_optimum(kernel):
    """A new point's latent position is the same alone as in a batch, and it is the optimum scipy's L-BFGS
    finds for that point alone (the eq. 29 objective written out here in NumPy, the kernel from its formula,
    from the same start). With the optional terms the fitted kernel's parameters are replaced by moderate ones
    (on these blobs the fit switches the RBF part off), so every term matters in the objective."""
    from scipy.linalg import solve_triangular as np_solve_triangular

    Y, _ = blobs()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        model = CGPLVM(3, n_inducing=6, beta=1.0, n_restarts=1, kernel=kernel, random_state=0).fit(Y)
    if kernel != "rbf":
        model.variance_, model.lengthscales_ = 1.0, model.latent_.std(0)
        model.bias_, model.linear_ = 0.3, np.array([0.2, 0.05]) / model.latent_.var(0)
    Y_new, _ = blobs(seed=1, per=6)
    batch = model.transform(Y_new)
    for i in (0, 7, 17):
        # scikit-learn's tolerance: a line search on values cannot resolve steps much below sqrt(eps)
        np.testing.assert_allclose(model.transform(Y_new[i : i + 1])[0], batch[i], rtol=0, atol=1e-7)
    # the objective of one point, from the fitted model's parameters alone
    Z, noise, Yc = model.inducing_, model.noise_, Y_new - model.mean_

    def kern(A, B):  # s² exp(−½ Σ_j (a_j − b_j)² / ℓ_j²) + b + Σ_j w_j a_j b_j
        scaled = (A[:, None, :] - B[None, :, :]) / model.lengthscales_
        return model.variance_ * np.exp(-0.5 * (scaled**2).sum(2)) + model.bias_ + (A * model.linear_) @ B.T

    Kmm = kern(Z, Z) + model.jitter * np.eye(len(Z))
    Kmn = kern(Z, model.latent_)
    L_mm = np.linalg.cholesky(Kmm)
    L_sigma = np.linalg.cholesky(Kmm + Kmn @ Kmn.T / noise)
    W = np.linalg.solve(Kmm + Kmn @ Kmn.T / noise, Kmn @ (Y - model.mean_)) / noise

    def objective(x, y):
        k = kern(x[None, :], Z)[0]
        a, b = np_solve_triangular(L_mm, k, lower=True), np_solve_triangular(L_sigma, k, lower=True)
        var = kern(x[None, :], x[None, :])[0, 0] - a @ a + b @ b + noise
        return 0.5 * np.sum((y - k @ W) ** 2) / var + 0.5 * Y.shape[1] * np.log(var)

    # the analytic gradient and Hessian of the Newton method against central differences of that objective
    for i in (0, 7, 17):
        x = batch[i] + np.array([0.3, -0.2])
        f, g, H = point_derivatives(x, Yc[i], Z, W, L_mm, L_sigma, model.variance_, model.lengthscales_, noise,
                                    model.bias_, model.linear_)  # fmt: skip
        assert f == pytest.approx(objective(x, Yc[i]), rel=1e-12)
        steps = 1e-5 * np.eye(2)
        np.testing.assert_allclose(g, [(objective(x + e, Yc[i]) - objective(x - e, Yc[i])) / 2e-5 for e in steps],
                                   rtol=1e-6, atol=1e-8)  # fmt: skip
        second = [[(objective(x + e + u, Yc[i]) - objective(x + e - u, Yc[i]) - objective(x - e + u, Yc[i])
                    + objective(x - e - u, Yc[i])) / 4e-10 for u in steps] for e in steps]  # fmt: skip
        np.testing.assert_allclose(H, second, rtol=1e-4, atol=1e-4)
    nearest = ((Yc[:, None, :] - (Y - model.mean_)[None, :, :]) ** 2).sum(2).argmin(1)
    for i in (0, 7, 17):
        peer = minimize(objective, model.latent_[nearest[i]], args=(Yc[i],), method="L-BFGS-B",
                        options={"ftol": 1e-15, "gtol": 1e-12})  # fmt: skip
        np.testing.assert_allclose(batch[i], peer.x, atol=1e-5)
        assert objective(batch[i], Yc[i]) <= peer.fun + 1e-9
