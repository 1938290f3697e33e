"""The protocols' building blocks against the library each replaces, on the pipeline's own data.

Each pair is timed 15 times in turn (shared among the rounds of run.py, a warm-up in each), threads pinned
(timing.py), and its outputs compared on the same input:

* the compiled margin objective (value and gradient of eq. 42's data terms, the impostors found on
  a grid) against the N × N NumPy reference it is tested with, at the random start and at the
  converged projection of a Pouring cross-validation fold of the grasp features (``data/features/
  grasps.parquet``, N = 1,030, d = 3; run ``make repro`` first);
* RLMCA's proximal gradient compiled (:mod:`holigrasp.metric.rlmca_prox`) against the NumPy loop it
  replaces (``proximal_gradient`` around ``rlmca_loss_grad``), a cross-validation fit (c = 2,
  λ = 0.3 per weighted target pair, 40 iterations at most) on 185 rows of that fold (the size of an
  affordance fold) and on all 1,030 (a task fold): time, and whether the transforms are equal;
* the SVM baseline (finite Newton) against scikit-learn's ``LinearSVC`` (liblinear, primal and dual)
  on the same fold with all 407 columns, and on its first 185 rows, fewer than the columns, where
  the Newton steps solve Woodbury's smaller system: time and objective value;
* the kNN vote against ``KNeighborsClassifier(3)``, fit and predict, on an affordance-sized fold
  (185 training and 79 test rows of the 3-dim RLMCA projection, the size the protocol queries most);
* Mean Shift (its climb compiled, every seed of a step in one call) against scikit-learn's ``MeanShift(bin_seeding=True)`` on the
  labelled 30 % of Wine, standardised, bandwidth at the 0.2 quantile;
* Affinity Propagation with its message passing compiled against scikit-learn's
  ``AffinityPropagation`` on the unlabelled 70 % of Vowel, standardised, at damping 0.97 (the
  largest and slowest of the fits ``uci_clustering`` makes of it);
* a CGPLVM fit (β = 1, the prior on correlations, one inducing point per class, as ``uci_clustering``
  fits them) on the labelled 30 % of Vowel, standardised, with its L-BFGS-B driven by
  :mod:`holigrasp.lbfgsb` against the same fit through ``scipy.optimize.minimize``;
* eq. 61's AMI (:mod:`holigrasp.evaluation.ami`) against scikit-learn's
  ``adjusted_mutual_info_score(average_method="max")`` on that fit's 158 labels.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import minimize
from sklearn.cluster import AffinityPropagation, MeanShift, estimate_bandwidth
from sklearn.datasets import load_wine
from sklearn.metrics import adjusted_mutual_info_score
from sklearn.model_selection import train_test_split
from sklearn.neighbors import KNeighborsClassifier
from sklearn.preprocessing import StandardScaler
from sklearn.svm import LinearSVC

from holigrasp.datasets.uci import load
from holigrasp.evaluation.affinity_propagation import CompiledAffinityPropagation
from holigrasp.evaluation.ami import ami
from holigrasp.evaluation.knn import KNearestClassifier
from holigrasp.evaluation.linear_svm import SquaredHingeSVC, squared_hinge_objective
from holigrasp.evaluation.mean_shift import mean_shift
from holigrasp.evaluation.protocol import pair_scale
from holigrasp.features.stack import read_feature_groups
from holigrasp.gplvm import cgplvm
from holigrasp.gplvm.cgplvm import CGPLVM
from holigrasp.grasping.tasks import task_problem
from holigrasp.lbfgsb import minimize_lbfgsb
from holigrasp.metric.kernels import margin_loss_grad
from holigrasp.metric.rlmca import (
    PROX_MEMORY,
    RLMCA,
    margin_pair_weights,
    proximal_gradient,
    rlmca_loss_grad,
    squared_distances,
    target_neighbours,
)
from holigrasp.metric.rlmca_prox import proximal_margin
from holigrasp.numpy_exact import DGEMM

from timing import conditions, interleaved, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
GRASPS = ROOT / "data" / "features" / "grasps.parquet"
DEMOS = ROOT / "data" / "raw" / "demos.parquet"


def _fold():
    """A Pouring cross-validation fold's standardised training rows (1,030 of the grasps) and labels."""
    if not GRASPS.exists():
        raise SystemExit(f"{GRASPS} is missing: run `make repro` before `make bench`")
    features = pd.read_parquet(GRASPS)
    columns = [c for cols in read_feature_groups(GRASPS).values() for c in cols]
    X, y, objects, _, _ = task_problem(features, pd.read_parquet(DEMOS).set_index("grasp_id"), "Pouring", columns)
    rows = np.sort(np.random.default_rng(0).permutation(len(y))[:1030])
    return StandardScaler().fit_transform(X[rows]), y[rows], objects[rows]


def _reference(Z, targets, y, weights, c):
    value, A = margin_pair_weights(squared_distances(Z), targets, y[:, None] != y[None, :], weights, 1.0, c,
                                   "smooth_hinge")  # fmt: skip
    degree = A.sum(1) + A.sum(0)
    return value, 2.0 * (degree[:, None] * Z - A @ Z - A.T @ Z)


def _prox_fits(X, y, objects, start) -> dict:
    """A cross-validation fit of RLMCA's proximal gradient (c = 2, λ = 0.3 per weighted target pair, 40
    iterations at most), compiled ("ours") and as the NumPy loop ("ref")."""
    targets, weights = target_neighbours(X, y, 3, objects), len(y) / np.bincount(y)[y]
    lam = 0.3 * pair_scale(y, 3)
    args = (X, targets, y, weights, 2.0, 0.0, 3, "smooth_hinge")
    return {"ours": lambda: proximal_margin(start, X, targets, y, weights, 2.0, lam, "smooth_hinge", 40, 1e-4,
                                            PROX_MEMORY, DGEMM),
            "ref": lambda: proximal_gradient(lambda flat: rlmca_loss_grad(flat, *args), start, lam, 40, 1e-4,
                                             PROX_MEMORY)}  # fmt: skip


def _svm_objective(model, X, y, C=1.0):
    X1, signs = np.hstack([X, np.ones((len(X), 1))]), np.where(y == model.classes_[1], 1.0, -1.0)
    return squared_hinge_objective(np.r_[model.coef_[0], model.intercept_], X1, signs, C)[0]


def _scipy_lbfgsb(fun, x0, args=(), maxiter=15000, **options):
    """scipy.optimize.minimize in the signature of holigrasp.lbfgsb.minimize_lbfgsb: the peer of its driver."""
    return minimize(fun, x0, args=args, jac=True, method="L-BFGS-B", options={"maxiter": maxiter, **options})


def _cgplvm_fit(Y, k: int, optimiser) -> CGPLVM:
    """CGPLVM's fit on Y with ``optimiser`` in place of its L-BFGS-B driver."""
    cgplvm.minimize_lbfgsb = optimiser
    try:
        return CGPLVM(k, n_inducing=k, beta=1.0, prior="correlation", random_state=0).fit(Y)
    finally:
        cgplvm.minimize_lbfgsb = minimize_lbfgsb


def run() -> dict:
    X, y, objects = _fold()
    targets = target_neighbours(X, y, 3, objects)
    weights = len(y) / np.bincount(y)[y]
    rng = np.random.default_rng(0)
    start = rng.standard_normal((3, X.shape[1])) / np.sqrt(X.shape[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        converged = RLMCA(3, c=2.0, lam=3000.0, init=start, max_iter=200, tol=1e-4).fit(X, y, targets=targets)
    rows = []
    for name, L in (("random start", start), ("converged", converged.components_)):
        Z = X @ L.T
        contenders = {"ours": lambda Z=Z: margin_loss_grad(Z, targets, y, weights, 1.0, 2.0, "smooth_hinge"),
                      "ref": lambda Z=Z: _reference(Z, targets, y, weights, 2.0)}  # fmt: skip
        times = interleaved(contenders, repeats=15)
        (v, g), (rv, rg) = contenders["ours"](), contenders["ref"]()
        agree = (
            f"value rel. {abs(v - rv) / abs(rv):.1e}, gradient max rel. {np.abs(g - rg).max() / np.abs(rg).max():.1e}"
        )
        rows.append([f"margin objective, {name}", spread(times["ours"], 1e3), "NumPy N × N reference",
                     spread(times["ref"], 1e3), ratio(times["ref"], times["ours"]), agree])  # fmt: skip

    for size in (185, len(y)):
        fits = _prox_fits(X[:size], y[:size], objects[:size], start)
        times = interleaved(fits, repeats=15)
        (L, n_iter, *_), (rL, *_) = fits["ours"](), fits["ref"]()
        agree = f"{n_iter} iterations, transforms {'equal bit for bit' if np.array_equal(L, rL) else 'DIFFER'}"
        rows.append([f"RLMCA proximal gradient compiled, {size:,} × {X.shape[1]}", spread(times["ours"], 1e3),
                     "the NumPy loop (proximal_gradient, rlmca_loss_grad)", spread(times["ref"], 1e3),
                     ratio(times["ref"], times["ours"]), agree])  # fmt: skip

    svms = {"ours": lambda: SquaredHingeSVC().fit(X, y),
            "primal": lambda: LinearSVC(dual=False, tol=1e-6, max_iter=10000).fit(X, y),
            # seeded: liblinear's dual coordinate descent visits the samples in a random order, so an unseeded peer
            # did different work in every fit (4.2 then 3.4 s a run apart, objective 45.5214 then 45.5151)
            "dual": lambda: LinearSVC(dual=True, tol=1e-6, max_iter=10000, random_state=0).fit(X, y)}  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        times = interleaved(svms, repeats=15)
        fitted = {name: fn() for name, fn in svms.items()}
    objective = {name: _svm_objective(m, X, y) for name, m in fitted.items()}
    for peer in ("primal", "dual"):
        rows.append(["linear SVM (Newton), 1,030 × 407", spread(times["ours"], 1e3),
                     f"LinearSVC, liblinear {peer}, tol 1e-6", spread(times[peer], 1e3), ratio(times[peer], times["ours"]),
                     f"objective ours {objective['ours']:.6g}, peer {objective[peer]:.6g}"])  # fmt: skip

    wide = {"ours": lambda: SquaredHingeSVC().fit(X[:185], y[:185]),
            "primal": lambda: LinearSVC(dual=False, tol=1e-6, max_iter=10000).fit(X[:185], y[:185])}  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        times = interleaved(wide, repeats=15)
        objective = {name: _svm_objective(fn(), X[:185], y[:185]) for name, fn in wide.items()}
    rows.append([f"linear SVM (Newton, Woodbury steps), 185 × {X.shape[1]}", spread(times["ours"], 1e3),
                 "LinearSVC, liblinear primal, tol 1e-6", spread(times["primal"], 1e3),
                 ratio(times["primal"], times["ours"]),
                 f"objective ours {objective['ours']:.6g}, peer {objective['primal']:.6g}"])  # fmt: skip

    P = X[:264] @ converged.components_.T  # an affordance-sized problem in the projection the kNN votes in
    Pa, Pb, ya, _ = train_test_split(P, y[:264], test_size=0.3, stratify=y[:264], random_state=0)
    knns = {"ours": lambda: KNearestClassifier(3).fit(Pa, ya).predict(Pb),
            "peer": lambda: KNeighborsClassifier(3).fit(Pa, ya).predict(Pb)}  # fmt: skip
    times = interleaved(knns, repeats=15)
    same = int((knns["ours"]() == knns["peer"]()).sum())
    rows.append(["kNN vote, fit + predict, 185 → 79 rows", spread(times["ours"], 1e3), "KNeighborsClassifier(3)",
                 spread(times["peer"], 1e3), ratio(times["peer"], times["ours"]), f"{same} of {len(Pb)} labels equal"])  # fmt: skip

    W, w = load_wine(return_X_y=True)
    W = StandardScaler().fit_transform(train_test_split(W, w, train_size=0.3, stratify=w, random_state=0)[0])
    bandwidth = float(estimate_bandwidth(W, quantile=0.2))
    shifts = {"ours": lambda: mean_shift(W, bandwidth),
              "peer": lambda: MeanShift(bandwidth=bandwidth, bin_seeding=True).fit(W)}  # fmt: skip
    times = interleaved(shifts, repeats=15)
    centres, labels = shifts["ours"]()
    peer = shifts["peer"]()
    agree = f"{len(centres)} centres, labels {'equal' if np.array_equal(labels, peer.labels_) else 'DIFFER'}"
    rows.append(["Mean Shift, Wine 30 %", spread(times["ours"], 1e3), "MeanShift(bin_seeding=True)",
                 spread(times["peer"], 1e3), ratio(times["peer"], times["ours"]), agree])  # fmt: skip

    V, v = load("vowel")
    A = StandardScaler().fit_transform(train_test_split(V, v, train_size=0.7, stratify=v, random_state=0)[0])
    propagations = {"ours": lambda: CompiledAffinityPropagation(damping=0.97, max_iter=400, random_state=0).fit(A),
                    "peer": lambda: AffinityPropagation(damping=0.97, max_iter=400, random_state=0).fit(A)}  # fmt: skip
    times = interleaved(propagations, repeats=15)
    ours, peer = propagations["ours"](), propagations["peer"]()
    same = np.array_equal(ours.labels_, peer.labels_) and ours.n_iter_ == peer.n_iter_
    agree = f"{len(ours.cluster_centers_indices_)} exemplars after {ours.n_iter_} iterations, labels {'equal' if same else 'DIFFER'}"
    rows.append([f"Affinity Propagation, Vowel 70 % ({len(A)} × {A.shape[1]}), damping 0.97", spread(times["ours"], 1e3),
                 "AffinityPropagation", spread(times["peer"], 1e3), ratio(times["peer"], times["ours"]), agree])  # fmt: skip

    V, _, truth, _ = train_test_split(V, v, train_size=0.3, stratify=v, random_state=0)
    V, k = StandardScaler().fit_transform(V), len(np.unique(v))
    fits = {"ours": lambda: _cgplvm_fit(V, k, minimize_lbfgsb), "peer": lambda: _cgplvm_fit(V, k, _scipy_lbfgsb)}
    times = interleaved(fits, repeats=15)
    ours, peer = fits["ours"](), fits["peer"]()
    agree = f"latent points {'equal bit for bit' if np.array_equal(ours.latent_, peer.latent_) else 'DIFFER'}"
    rows.append([f"CGPLVM fit, Vowel 30 % ({len(V)} × {V.shape[1]}), holigrasp.lbfgsb", spread(times["ours"], 1e3),
                 "the same fit through scipy.optimize.minimize", spread(times["peer"], 1e3),
                 ratio(times["peer"], times["ours"]), agree])  # fmt: skip

    scores = {"ours": lambda: ami(truth, ours.labels_),
              "peer": lambda: adjusted_mutual_info_score(truth, ours.labels_, average_method="max")}  # fmt: skip
    times = interleaved(scores, repeats=15)
    agree = "equal bit for bit" if scores["ours"]() == scores["peer"]() else "DIFFER"
    rows.append([f"AMI (eq. 61), {len(truth)} labels", spread(times["ours"], 1e3),
                 'adjusted_mutual_info_score(average_method="max")', spread(times["peer"], 1e3),
                 ratio(times["peer"], times["ours"]), agree])  # fmt: skip
    return {
        "title": "Protocol building blocks against the libraries they replace",
        "columns": ["ours", "ms, median (min–max) of 15", "peer", "peer ms", "peer / ours, run by run", "same answer"],
        "rows": rows,
        "notes": f"A ratio whose range holds 1 is a tie. {conditions()}.",
    }
