"""The compiled proximal gradient of RLMCA against the NumPy loop it replaces: the same iterates, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

import holigrasp.metric.rlmca as rlmca_module
from holigrasp.metric.rlmca import PROX_MEMORY, RLMCA, proximal_gradient, rlmca_loss_grad, target_neighbours
from holigrasp.metric.rlmca_prox import proximal_margin
from holigrasp.numpy_exact import AVAILABLE, DGEMM

pytestmark = [pytest.mark.unit, pytest.mark.skipif(not AVAILABLE, reason="NumPy's BLAS is not its wheel's OpenBLAS")]


def problem(seed, n, dim, d, classes):
    """Classes that differ in a few features, the rest noise; targets and class weights as RLMCA.fit makes them."""
    rng = np.random.default_rng(seed)
    y = rng.integers(0, classes, n)
    y[: classes * 4] = np.repeat(np.arange(classes), 4)
    X = rng.standard_normal((n, dim))
    X[:, : max(1, dim // 10)] += 1.5 * y[:, None]
    counts = np.bincount(y)
    return X, y, target_neighbours(X, y, 3), n / counts[y], rng.standard_normal((d, dim)) / np.sqrt(dim)


CASES = [  # seed, N, D, d, classes, c, lam, loss, max_iter
    (0, 40, 5, 2, 2, 1.0, 0.5, "smooth_hinge", 200),
    (1, 150, 234, 3, 2, 2.0, 40.0, "smooth_hinge", 40),  # a cross-validation fit of the affordance protocol
    (2, 150, 234, 3, 2, 0.5, 400.0, "smooth_hinge", 200),  # most columns shrunk to zero
    (3, 90, 30, 5, 3, 1.0, 5.0, "hinge", 100),
    (4, 60, 12, 12, 4, 1.0, 1.0, "smooth_hinge", 3),  # stops at its cap, unconverged
    (5, 200, 407, 3, 2, 2.0, 100.0, "smooth_hinge", 60),  # the grasp features' width
]


@pytest.mark.parametrize("case", CASES)
def test_compiled_iterates_equal_the_numpy_loop(case):
    seed, n, dim, d, classes, c, lam, loss, max_iter = case
    X, y, targets, weights, L0 = problem(seed, n, dim, d, classes)
    args = (X, targets, y, weights, c, 0.0, d, loss)
    expected = proximal_gradient(lambda flat: rlmca_loss_grad(flat, *args), L0, lam, max_iter, 1e-4, PROX_MEMORY)
    got = proximal_margin(L0, X, targets, y, weights, c, lam, loss, max_iter, 1e-4, PROX_MEMORY, DGEMM)
    np.testing.assert_array_equal(got[0], expected[0])
    assert got[1:] == expected[1:]  # iterations, converged, objective
    if seed == 2:
        assert (np.linalg.norm(got[0].reshape(d, dim), axis=0) == 0).sum() > dim // 2  # the shrink zeroed columns
    if seed == 4:
        assert not got[2] and got[1] == 3


@pytest.mark.parametrize("balanced", [False, True])
def test_fit_gives_the_numpy_loops_transform(balanced, monkeypatch):
    """RLMCA.fit through the compiled loop and, with NumPy's BLAS declared unreachable, through the NumPy loop."""
    X, y, *_ = problem(7, 120, 50, 3, 3)
    model = RLMCA(n_components=3, lam=1000.0, balanced=balanced, max_iter=80, random_state=3)
    compiled = model.fit(X, y)
    L, n_iter, converged, loss = compiled.components_.copy(), compiled.n_iter_, compiled.converged_, compiled.loss_
    monkeypatch.setattr(rlmca_module, "NUMPY_BLAS_REACHABLE", False)
    reference = RLMCA(**model.get_params()).fit(X, y)
    np.testing.assert_array_equal(L, reference.components_)
    assert (n_iter, converged, loss) == (reference.n_iter_, reference.converged_, reference.loss_)
    assert (np.linalg.norm(L, axis=0) == 0).any()  # the penalty zeroed columns: the shrink's branch is exercised


def test_fortran_ordered_data_take_the_numpy_loop():
    """The compiled products assume C order; an F-ordered X gets the NumPy loop and the same transform."""
    X, y, *_ = problem(8, 80, 20, 2, 2)
    model = RLMCA(n_components=2, lam=2.0, max_iter=50, random_state=0)
    np.testing.assert_array_equal(model.fit(np.asfortranarray(X), y).components_,
                                  RLMCA(**model.get_params()).fit(X, y).components_)  # fmt: skip
