"""metric-learn (an optional, benchmark-only peer) on scikit-learn ≥ 1.8.

metric-learn 0.7.0, the newest release, calls ``check_array(..., force_all_finite=...)``, a
keyword scikit-learn 1.8 removed (it is ``ensure_all_finite`` now). Rather than hold back the
project's scikit-learn, :func:`import_metric_learn` patches metric-learn's two validation
helpers to translate the keyword. Nothing in the pipeline depends on metric-learn.
"""

from __future__ import annotations

import functools
from types import ModuleType


def _translate(check):
    @functools.wraps(check)
    def wrapper(*args, force_all_finite=None, **kwargs):
        if force_all_finite is not None:
            kwargs.setdefault("ensure_all_finite", force_all_finite)
        return check(*args, **kwargs)

    return wrapper


def import_metric_learn() -> ModuleType:
    """``metric_learn``, patched for this scikit-learn; ImportError if it is not installed."""
    import metric_learn
    import metric_learn._util as util
    from sklearn.utils import validation

    if not getattr(util, "_holigrasp_patched", False):
        util.check_array = _translate(validation.check_array)
        util.check_X_y = _translate(validation.check_X_y)
        util._holigrasp_patched = True
    return metric_learn
