"""CGPLVM against GPy's SparseGPLVM: fit time and clustering AMI on the same data in one run.

Standardised Iris and Wine, 2-D latent space, 12 inducing points, ARD RBF kernel, 3 seeds each.
GPy 1.15 ``SparseGPLVM`` (the same Titsias bound; our β = 0 objective equals its
``log_likelihood()``) is optimised with L-BFGS and clustered by k-means on its latent means,
as a user of GPy would; ours assigns points through the inducing points (CGPLVM, β = 1) and, for
the like-for-like fit, the plain sparse GP-LVM (β = 0) with the same rule. Time is the mean fit
time per seed, including JAX's compilation on the first fit of a shape.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from sklearn.cluster import KMeans
from sklearn.datasets import load_iris, load_wine
from sklearn.metrics import adjusted_mutual_info_score
from sklearn.preprocessing import StandardScaler

from holigrasp.gplvm.cgplvm import CGPLVM

SEEDS = (0, 1, 2)
M = 12


METHODS = ("GPy SparseGPLVM + k-means (peer)", "holigrasp GP-LVM (β = 0)", "holigrasp CGPLVM (β = 1)")


def _labels(method: str, Y: np.ndarray, k: int, seed: int) -> np.ndarray:
    if method == METHODS[0]:
        import GPy

        np.random.seed(seed)  # noqa: NPY002  (GPy draws its inducing inputs from NumPy's global generator)
        model = GPy.models.SparseGPLVM(Y, 2, kernel=GPy.kern.RBF(2, ARD=True), num_inducing=M)
        model.optimize("lbfgsb", max_iters=1000, messages=False)
        return KMeans(k, n_init=10, random_state=seed).fit_predict(np.asarray(model.X))
    beta = 0.0 if method == METHODS[1] else 1.0
    return CGPLVM(k, n_inducing=M, beta=beta, random_state=seed).fit(Y).labels_


def run() -> dict:
    rows = []
    for loader in (load_iris, load_wine):
        X, y = loader(return_X_y=True)
        Y = StandardScaler().fit_transform(X)
        k = len(np.unique(y))
        seconds = {}
        for name in METHODS:
            times, amis = [], []
            for seed in SEEDS:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t0 = time.perf_counter()
                    labels = _labels(name, Y, k, seed)
                    times.append(time.perf_counter() - t0)
                amis.append(adjusted_mutual_info_score(y, labels))
            seconds[name] = float(np.mean(times))
            rows.append([loader.__name__.removeprefix("load_"), name, seconds[name], None, float(np.mean(amis)),
                         float(np.min(amis)), float(np.max(amis))])  # fmt: skip
        peer = seconds[METHODS[0]]
        for row in rows[-len(METHODS) :]:
            row[3] = peer / row[2]
    return {
        "title": "CGPLVM against GPy SparseGPLVM (2-D latent, 12 inducing points)",
        "columns": ["dataset", "method", "seconds per fit", "GPy time / this", "mean AMI", "min AMI", "max AMI"],
        "rows": rows,
        "notes": f"Seeds {list(SEEDS)}; our fits use 3 restarts from PCA (the default), GPy one optimisation from PCA.",
    }
