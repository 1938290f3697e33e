"""The metric-learn shim translates the keyword scikit-learn 1.8 removed."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.utils.validation import check_array

from holigrasp.metric.compat import _translate

pytestmark = pytest.mark.unit


def test_force_all_finite_becomes_ensure_all_finite():
    checked = _translate(check_array)
    X = np.array([[1.0, np.nan]])
    np.testing.assert_array_equal(checked(X, force_all_finite=False), X)  # allowed through
    with pytest.raises(ValueError, match="NaN"):
        checked(X, force_all_finite=True)
    with pytest.raises(TypeError):
        check_array(X, force_all_finite=False)  # what metric-learn 0.7.0 would call without the shim
