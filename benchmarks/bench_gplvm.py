"""CGPLVM against GPy's SparseGPLVM: fit time and clustering AMI on the same data in one run.

Standardised Iris and Wine, 2-D latent space, 12 inducing points, ARD RBF kernel, 3 seeds each.
GPy 1.15 ``SparseGPLVM`` (the same Titsias bound; our β = 0 objective equals its
``log_likelihood()``) is optimised with L-BFGS and clustered by k-means on its latent means,
as a user of GPy would; ours assigns points through the inducing points (CGPLVM, β = 1) and, for
the like-for-like fit, the plain sparse GP-LVM (β = 0) with the same rule. The first run of each
method is reported on its own; then the methods take turns, 15 warm runs each shared among the rounds of run.py,
and the ratio is taken run by run. Our bound is numba code, compiled once per machine (for every
problem shape at once) and cached on disk; that compilation is timed on its own, in a fresh process
with an empty cache directory, so the first run here loads it and compiles nothing.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
from sklearn.cluster import KMeans
from sklearn.datasets import load_iris, load_wine
from sklearn.metrics import adjusted_mutual_info_score
from sklearn.preprocessing import StandardScaler

from holigrasp.gplvm.cgplvm import CGPLVM

from timing import conditions, interleaved, per_round, pooled, ratio, spread

SEEDS = (0, 1, 2)
M = 12
COMPILES = 5  # fresh processes timing the compilation in all, shared among the rounds of run.py (timing.per_round)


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


def _dataset_rows(loader) -> list[list]:
    """The three methods on one dataset: a first run each, then warm runs taking turns (15 each in all)."""
    X, y = loader(return_X_y=True)
    Y = StandardScaler().fit_transform(X)
    k = len(np.unique(y))
    amis: dict[str, list[float]] = {}

    def fit_seeds(name: str) -> None:  # one contender: a fit per seed (the timed unit)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            amis[name] = [adjusted_mutual_info_score(y, _labels(name, Y, k, seed)) for seed in SEEDS]

    first = {}
    for name in METHODS:  # the first run of each
        t0 = time.perf_counter()
        fit_seeds(name)
        first[name] = time.perf_counter() - t0
    times = interleaved({name: (lambda n=name: fit_seeds(n)) for name in METHODS}, repeats=15, warmup=0)
    rows = []
    for name in METHODS:
        per_fit = [t / len(SEEDS) for t in times[name]]
        rows.append([loader.__name__.removeprefix("load_"), name, f"{first[name] / len(SEEDS):.3g}",
                     spread(per_fit), ratio(times[METHODS[0]], times[name]) if name != METHODS[0] else "",
                     float(np.mean(amis[name])), float(np.min(amis[name])), float(np.max(amis[name]))])  # fmt: skip
    return rows


_FIRST_CALL = """
import time, numpy as np
from holigrasp.gplvm.bound import Layout, negative_objective
layout = Layout(20, 4, 2)
theta = np.random.default_rng(0).normal(size=layout.size)
start = time.perf_counter()
negative_objective(theta, np.ones((20, 3)), layout, 1.0, 0.0)
print(time.perf_counter() - start)
"""


def compile_seconds() -> float:
    """Seconds of the bound's first call in a fresh process with an empty numba cache: its compilation."""
    with tempfile.TemporaryDirectory(prefix="holigrasp-bench-numba-") as cache:
        out = subprocess.run([sys.executable, "-c", _FIRST_CALL], capture_output=True, text=True, check=True,
                             env={**os.environ, "NUMBA_CACHE_DIR": cache})  # fmt: skip
    return float(out.stdout.split()[-1])


def run() -> dict:
    compiled = pooled({"compile": [compile_seconds() for _ in range(per_round(COMPILES))]})["compile"]
    rows = [row for loader in (load_iris, load_wine) for row in _dataset_rows(loader)]
    rows.append(["any", "numba compiles our bound and its gradient (once per machine)", spread(compiled), "",
                 "", "", "", ""])  # fmt: skip
    return {
        "title": "CGPLVM against GPy SparseGPLVM (2-D latent, 12 inducing points)",
        "columns": [
            "dataset",
            "method",
            f"first run, s per fit (the compilation: median (min–max) of {COMPILES} fresh processes)",
            "warm, s per fit: median (min–max) of 15",
            "GPy time / this, run by run",
            "mean AMI",
            "min AMI",
            "max AMI",
        ],  # fmt: skip
        "rows": rows,
        "notes": f"Seeds {list(SEEDS)}; our fits use 3 restarts from PCA (the default), GPy one optimisation from PCA. "
        f"The methods take turns after a first run of each (timing.py); a ratio whose range holds 1 is a tie. "
        f"{conditions()}.",
    }
