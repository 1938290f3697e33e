"""numba's on-disk cache, invalidated by the files a compiled function inlines as well as by its own.

numba keys a cached function (``cache=True``) on its own source file's modification time and
size only. A compiled function that calls jitted functions of another file carries their machine
code in its cache entry, so after that file changes it keeps running the old code until its
cache files are deleted (numba issue #1833; numba's user guide, "Cache invalidation"). An edit of
:mod:`holigrasp.metric.kernels` left ``rlmca_prox._iterate`` running the old margin kernel that way.

:func:`key_on` makes the stamp numba compares with the one in the cache index the tuple of the
function's own stamp and the stamps (modification time, size) of the files of the functions it
calls: a change in any of them makes the entry stale, as an edit of the function's own file does,
and numba compiles again and rewrites the index. It sets the stamp on numba's cache object
(``dispatcher._cache._cache_file._source_stamp``, numba 0.68): not public API, so
``tests/test_numba_cache.py`` checks both numba's stale behaviour without it and the fresh one with it.
"""

from __future__ import annotations

import os
from collections.abc import Callable


def _stamp(path: str) -> tuple[float, int]:
    """numba's stamp of a source file: its modification time and size."""
    status = os.stat(path)
    return status.st_mtime, status.st_size


def key_on(*callees) -> Callable:
    """Decorator for a ``numba.njit(cache=True)`` dispatcher: its cache entry is also stale when the file of any
    of ``callees`` (jitted functions it calls from other files) changed. Without a cache it does nothing."""
    files = sorted({callee.py_func.__code__.co_filename for callee in callees})

    def decorate(dispatcher):
        cache_file = getattr(dispatcher._cache, "_cache_file", None)  # NullCache (cache=False) has none
        if cache_file is not None:
            cache_file._source_stamp = (cache_file._source_stamp, *(_stamp(path) for path in files))
        return dispatcher

    return decorate
