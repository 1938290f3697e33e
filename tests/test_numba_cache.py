"""numba's cache after an edit of a file a compiled function inlines: stale without key_on, fresh with it.

Each run is a new interpreter, as a pipeline stage is; the callee's file is rewritten between
runs with a later modification time, as an edit is.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

CALLER = """
import numba
from callee import value
{decorator}
@numba.njit(cache=True)
def outer():
    return value() + 0
print(outer())
"""


def run(directory) -> int:
    environment = {**os.environ, "PYTHONPATH": str(directory), "NUMBA_CACHE_DIR": str(directory / "cache")}
    done = subprocess.run([sys.executable, str(directory / "caller.py")], env=environment, capture_output=True,
                          text=True, check=True)  # fmt: skip
    return int(done.stdout.split()[-1])


def write_callee(directory, number: int, mtime: float) -> None:
    path = directory / "callee.py"
    path.write_text(f"import numba\n\n@numba.njit(cache=True)\ndef value():\n    return {number}\n")
    os.utime(path, (mtime, mtime))


@pytest.mark.parametrize("keyed", [False, True], ids=["numba alone", "key_on"])
def test_an_edit_of_the_callee_reaches_the_cached_caller_only_with_key_on(tmp_path, keyed):
    decorator = "from holigrasp.numba_cache import key_on\n@key_on(value)" if keyed else ""
    (tmp_path / "caller.py").write_text(textwrap.dedent(CALLER.format(decorator=decorator)))
    write_callee(tmp_path, 1, 1_700_000_000)
    assert run(tmp_path) == 1
    write_callee(tmp_path, 2, 1_700_000_100)
    # numba keys the caller on its own file, so alone it runs the callee it compiled first (numba issue #1833);
    # should numba come to track callees itself, the first case fails and key_on can go
    assert run(tmp_path) == (2 if keyed else 1)
    [index] = (tmp_path / "cache").rglob("caller.outer-*.nbi")
    written = index.stat().st_mtime_ns
    assert run(tmp_path) == (2 if keyed else 1)
    assert index.stat().st_mtime_ns == written  # the entry is reused, not compiled and written again
