"""Outputs swapped as one unit: a failure at any point of the swap, or a killed process, leaves the previous set."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from holigrasp.io import outputs
from holigrasp.io.outputs import OutputError, recover, replaced_together

pytestmark = pytest.mark.unit


def layout(root: Path) -> tuple[list[Path], list[Path]]:
    """A stage's outputs like the render stage's: two tables, a metrics file, a directory of files."""
    return [root / "raw" / "objects.parquet", root / "raw" / "captures.parquet", root / "metrics" / "m.json"], \
        [root / "raw" / "captures"]  # fmt: skip


def write_generation(tmp: dict[Path, Path], files: list[Path], directories: list[Path], tag: str) -> None:
    for path in files:
        tmp[path].write_text(f"{tag} {path.name}")
    for directory in directories:
        for k in range(3):
            (tmp[directory] / f"{tag}_{k}.mcap").write_text(tag)


def snapshot(root: Path) -> dict[str, str]:
    """Every file under ``root`` with its content (hidden ones included: nothing may be left over)."""
    return {str(p.relative_to(root)): p.read_text() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture()
def previous(tmp_path) -> tuple[Path, dict[str, str]]:
    files, directories = layout(tmp_path)
    with replaced_together("stage", files, directories) as tmp:
        write_generation(tmp, files, directories, "old")
    return tmp_path, snapshot(tmp_path)


def test_the_new_set_replaces_the_old_one(previous):
    root, before = previous
    assert sorted(before) == ["metrics/m.json", "raw/captures.parquet", "raw/captures/old_0.mcap",
                              "raw/captures/old_1.mcap", "raw/captures/old_2.mcap", "raw/objects.parquet"]  # fmt: skip
    files, directories = layout(root)
    with replaced_together("stage", files, directories) as tmp:
        write_generation(tmp, files, directories, "new")
    assert sorted(snapshot(root)) == [k.replace("old", "new") for k in sorted(before)]


def count_replaces(root: Path) -> int:
    calls = []
    real = os.replace
    files, directories = layout(root.with_name(root.name + "_count"))
    with replaced_together("stage", files, directories) as tmp:
        write_generation(tmp, files, directories, "a")
    os.replace = lambda *a: (calls.append(a), real(*a))[1]
    try:
        with replaced_together("stage", files, directories) as tmp:
            write_generation(tmp, files, directories, "b")
    finally:
        os.replace = real
    return len(calls)


def test_a_failure_at_every_step_of_the_swap_leaves_the_previous_set(previous, monkeypatch):
    root, before = previous
    steps = count_replaces(root)
    assert steps == 9  # the journal put in place; each of four outputs: the previous moved aside, the new moved in
    files, directories = layout(root)
    real = os.replace
    for failing in range(steps):
        calls = []

        def flaky(src, dst, failing=failing, calls=calls):
            calls.append(src)
            if len(calls) - 1 == failing:
                raise OSError(28, "No space left on device", str(dst))
            real(src, dst)

        monkeypatch.setattr(outputs.os, "replace", flaky)
        with pytest.raises(OutputError, match="previous (ones are back in place|outputs are untouched).*No space left"):
            with replaced_together("stage", files, directories) as tmp:
                write_generation(tmp, files, directories, "new")
        monkeypatch.setattr(outputs.os, "replace", real)
        assert snapshot(root) == before, f"failing rename {failing}"


class Killed(BaseException):
    """The process dies (SIGKILL, power): nothing after this point runs."""


def test_a_swap_killed_midway_is_rolled_back_by_the_next_run(previous, monkeypatch):
    root, before = previous
    files, directories = layout(root)
    real = os.replace
    calls = []

    def dies(src, dst):
        calls.append(src)
        if len(calls) == 5:  # the journal in place, two outputs swapped, the third moved aside
            raise Killed
        real(src, dst)

    monkeypatch.setattr(outputs.os, "replace", dies)
    with pytest.raises(Killed):
        with replaced_together("stage", files, directories) as tmp:
            write_generation(tmp, files, directories, "new")
    monkeypatch.setattr(outputs.os, "replace", real)
    journal = root / ".stage.swap.json"
    assert journal.is_file() and snapshot(root) != before
    assert recover(journal) and not journal.exists()
    assert snapshot(root) == before


def test_the_next_run_removes_an_interrupted_runs_temporaries(previous):
    root, before = previous
    (root / "raw" / ".captures.parquet.x1y2.tmp").write_text("half a table")
    (root / "raw" / "..objects.parquet.x1.tmp.y2.tmp").write_text("a helper's own temporary inside ours")
    (root / "raw" / ".captures.ab12.tmp").mkdir()
    (root / "raw" / ".captures.ab12.tmp" / "half.mcap").write_text("x")
    files, directories = layout(root)
    with pytest.raises(ValueError, match="the stage failed"):
        with replaced_together("stage", files, directories):
            raise ValueError("the stage failed")
    assert snapshot(root) == before


def test_a_write_failure_in_the_block_is_a_message_and_touches_nothing(previous):
    root, before = previous
    files, directories = layout(root)
    with pytest.raises(OutputError, match="writing the outputs failed, the previous ones are untouched"):
        with replaced_together("stage", files, directories):
            raise PermissionError(13, "Permission denied", str(files[0]))
    assert snapshot(root) == before


def test_a_torn_journal_is_dropped_and_touches_nothing(previous):
    """A journal that cannot be read was never in place (it is renamed in complete): nothing was swapped."""
    root, before = previous
    (root / ".stage.swap.json").write_text('[{"path": "raw/obj')
    files, directories = layout(root)
    with pytest.raises(ValueError, match="stop"):
        with replaced_together("stage", files, directories):
            raise ValueError("stop")
    assert snapshot(root) == before
