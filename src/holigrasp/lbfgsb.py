"""Scipy's L-BFGS-B without its per-evaluation Python wrapper: the same iterates, bit for bit, in less time.

``scipy.optimize.minimize(method="L-BFGS-B")`` drives the compiled routine ``setulb`` by reverse
communication: ``setulb`` asks for f and ∇f at a point, Python evaluates them and calls it again.
Between the two, scipy's ``ScalarFunction`` copies and compares x, memoises the value and the gradient
and counts the calls, and the loop builds an ``OptimizeResult`` for the callback at every iteration.
For an objective of tens of microseconds that wrapper costs more than the objective: in a labelled
Vowel split of ``uci_clustering`` (one thread) scipy's loop and wrapper took about 90 µs per
evaluation against 75 µs in the compiled GP-LVM bound. :func:`minimize_lbfgsb` calls the same
``setulb`` with the same workspace and the same defaults, so every iterate, the final x and the
iteration count are scipy's exactly (tests/test_lbfgsb.py compares them bit for bit), without the
wrapper: that Vowel split took 10.5 s instead of 12.5, and a CGPLVM fit to 30 % of Vowel runs 1.39 times as
fast as the same fit through ``minimize`` (BENCHMARKS.md, "Protocol building blocks").

It uses scipy's private ``scipy.optimize._lbfgsb.setulb``, whose signature is that of scipy ≥ 1.15 (the C
translation of the Fortran code); the test against ``scipy.optimize.minimize`` fails if it changes. No
bounds: the project's objectives are unconstrained.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import OptimizeResult, _lbfgsb
from scipy.optimize._lbfgsb_py import status_messages, task_messages

# scipy's defaults for method="L-BFGS-B" (scipy.optimize.show_options("minimize", "L-BFGS-B"))
MAXCOR = 10  # stored correction pairs
FTOL = 2.2204460492503131e-09  # stop when the relative reduction of f is below this
GTOL = 1e-5  # ... or the largest gradient entry is below this
MAXFUN = 15000  # evaluations
MAXLS = 20  # line-search steps per iteration

_FG, _NEW_X, _CONVERGENCE, _STOP = 3, 1, 4, 5  # setulb's task codes (scipy's status_messages)
_MAXFUN_REACHED, _MAXITER_REACHED = 502, 504


def minimize_lbfgsb(fun: Callable[..., tuple[float, np.ndarray]], x0: np.ndarray, args: tuple = (),
                    maxiter: int = 15000, gtol: float = GTOL, ftol: float = FTOL) -> OptimizeResult:  # fmt: skip
    """``scipy.optimize.minimize(fun, x0, args, jac=True, method="L-BFGS-B", options={"maxiter": maxiter,
    "gtol": gtol, "ftol": ftol})``, the same result without scipy's wrapper around each evaluation.

    ``fun(x, *args)`` returns (f, ∇f) at a copy of x (n,). The result has scipy's fields ``x``, ``fun``,
    ``jac``, ``nit``, ``nfev``, ``status`` (0 converged, 1 out of iterations or evaluations, 2 stopped
    abnormally), ``success`` and ``message``.
    """
    x = np.array(x0, dtype=np.float64).ravel()
    n = x.size
    f = np.array(0.0)
    g = np.zeros(n)
    unbounded = np.zeros(n, np.int32)
    lower, upper = np.zeros(n), np.zeros(n)
    wa = np.zeros(2 * MAXCOR * n + 5 * n + 11 * MAXCOR * MAXCOR + 8 * MAXCOR)
    iwa = np.zeros(3 * n, np.int32)
    task, ln_task = np.zeros(2, np.int32), np.zeros(2, np.int32)
    lsave, isave, dsave = np.zeros(4, np.int32), np.zeros(44, np.int32), np.zeros(29)
    factr = ftol / np.finfo(float).eps
    nit = nfev = 0
    while True:
        _lbfgsb.setulb(MAXCOR, x, lower, upper, unbounded, f, g, factr, gtol, wa, iwa, task, lsave, isave, dsave,
                       MAXLS, ln_task)  # fmt: skip
        if task[0] == _FG:
            value, gradient = fun(x.copy(), *args)
            nfev += 1
            f = np.array(value, dtype=np.float64)
            g = np.asarray(gradient, dtype=np.float64)
        elif task[0] == _NEW_X:
            nit += 1
            if nit >= maxiter:
                task[:] = _STOP, _MAXITER_REACHED
            elif nfev > MAXFUN:
                task[:] = _STOP, _MAXFUN_REACHED
        else:
            break
    status = 0 if task[0] == _CONVERGENCE else 1 if (nfev > MAXFUN or nit >= maxiter) else 2
    return OptimizeResult(x=x, fun=float(f), jac=g, nit=nit, nfev=nfev, status=status, success=status == 0,
                          message=f"{status_messages[int(task[0])]}: {task_messages[int(task[1])]}")  # fmt: skip
