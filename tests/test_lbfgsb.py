"""holigrasp.lbfgsb against scipy.optimize.minimize(method="L-BFGS-B"): the same iterates bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize, rosen, rosen_der

from holigrasp.gplvm.bound import Layout, negative_objective
from holigrasp.lbfgsb import minimize_lbfgsb


def rosenbrock(x, scale=1.0):
    return scale * rosen(x), scale * rosen_der(x)


def gplvm_problem():
    """A GP-LVM bound with the correlation prior on 40 points of two blobs (the objective CGPLVM minimises)."""
    rng = np.random.default_rng(3)
    Y = np.vstack([rng.normal(0, 1, (20, 4)), rng.normal(4, 1, (20, 4))])
    Y -= Y.mean(0)
    layout = Layout(40, 4, 2, False, False, True)
    theta0 = Layout.pack(rng.standard_normal((40, 2)), rng.standard_normal((4, 2)), 0.0, np.zeros(2), np.log(0.1))
    return negative_objective, theta0, (Y, layout, 10.0, 0.0, 1e-6, True)


def scipy_result(fun, x0, args, **options):
    return minimize(fun, x0, args=args, jac=True, method="L-BFGS-B", options=options)


@pytest.mark.parametrize("problem", ["rosenbrock", "gplvm"])
@pytest.mark.parametrize("options", [{}, {"maxiter": 7}, {"gtol": 1e-3, "ftol": 1e-6}])
def test_the_same_iterates_as_scipy_bit_for_bit(problem, options):
    """Every point the objective is asked for, the final x and f, the counts and the message are scipy's."""
    fun, x0, args = (
        (rosenbrock, np.array([-1.2, 1.0, 0.7, -0.4]), (2.0,)) if problem == "rosenbrock" else gplvm_problem()
    )
    seen = {"scipy": [], "ours": []}

    def recording(name):
        def wrapped(x, *a):
            seen[name].append(x.copy())
            return fun(x, *a)

        return wrapped

    peer = scipy_result(recording("scipy"), x0, args, **options)
    ours = minimize_lbfgsb(recording("ours"), x0, args, **options)
    assert len(seen["ours"]) == len(seen["scipy"]) == ours.nfev == peer.nfev > 3
    assert all(np.array_equal(a, b) for a, b in zip(seen["ours"], seen["scipy"], strict=True))
    assert np.array_equal(ours.x, peer.x) and ours.fun == peer.fun and np.array_equal(ours.jac, peer.jac)
    assert (ours.nit, ours.status, ours.success, ours.message) == (peer.nit, peer.status, peer.success, peer.message)


def test_it_stops_at_maxiter_and_says_so():
    ours = minimize_lbfgsb(rosenbrock, np.array([-1.2, 1.0]), maxiter=3)
    assert ours.nit == 3 and ours.status == 1 and not ours.success
    assert ours.message == "STOP: TOTAL NO. OF ITERATIONS REACHED LIMIT"


def test_it_reaches_the_minimum_of_an_analytic_quadratic():
    """f(x) = ½ (x − c)ᵀ A (x − c), minimum at c: converged there (the f-reduction test off), with the CONVERGENCE status."""
    rng = np.random.default_rng(0)
    B = rng.standard_normal((6, 6))
    A, c = B @ B.T + 6 * np.eye(6), rng.standard_normal(6)
    ours = minimize_lbfgsb(lambda x: (0.5 * (x - c) @ A @ (x - c), A @ (x - c)), np.zeros(6), gtol=1e-10, ftol=0.0)
    assert ours.success and ours.message.startswith("CONVERGENCE")
    np.testing.assert_allclose(ours.x, c, atol=1e-8)


def test_the_objective_gets_a_copy_of_x():
    """The objective may keep the point it was given: setulb's in-place updates of x do not reach it."""
    points = []

    def keeping(x):
        points.append(x)
        return float(x @ x), 2 * x

    ours = minimize_lbfgsb(keeping, np.array([3.0, -2.0]))
    assert ours.success and len(points) > 2 and len({p.tobytes() for p in points}) == len(points)
