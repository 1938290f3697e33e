"""A stage's outputs replaced as one unit: all of the new ones, or all of the previous ones.

:func:`replaced_together` hands out a temporary path beside each output (a file or a directory);
when the block succeeds, the outputs are swapped in under a journal:

1. ``<parent>/.<name>.swap.json`` is written, listing each output and whether it existed;
2. each existing output is renamed to ``.<output>.old``, then its temporary renamed into place;
3. the journal is removed — the commit point — and the ``.old`` copies deleted.

An I/O failure while the block writes the temporaries, or in step 2, leaves or puts the previous
outputs back: step 2 rolls back at once (every ``.old`` copy renamed back, the new outputs of outputs
that did not exist removed); a process killed in step 2 leaves the journal, and the next call with
the same name rolls back first. Either way the previous outputs are complete and consistent
again (every capture row's MCAP file exists). Temporaries and ``.old`` copies an interrupted run
left beside the outputs are removed before anything is written. Such a failure raises
:class:`OutputError`, a one-line message (the stage prints it) rather than a traceback.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from holigrasp.errors import InputError
from holigrasp.io.atomic import _umask  # the one-file helper's: the same permissions as its outputs


class OutputError(InputError):
    """A stage's outputs could not be written or swapped in; reported like an input error, in one line."""


def _backup(path: Path) -> Path:
    return path.with_name(f".{path.name}.old")


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()


def _roll_back(entries: list[dict]) -> None:
    """Put back every output of an unfinished swap as it was before it (the journal's entries)."""
    for entry in entries:
        final, backup = Path(entry["path"]), _backup(Path(entry["path"]))
        if entry["existed"] and backup.exists():
            _remove(final)
            os.replace(backup, final)
        elif not entry["existed"]:
            _remove(final)


def _sweep(outputs: list[Path]) -> None:
    """Remove the temporaries and ``.old`` copies an interrupted run left beside ``outputs``.

    ``..<name>.*`` too: a helper that writes atomically into a handed-out temporary puts its own
    temporary beside it.
    """
    for path in outputs:
        for pattern in (f".{path.name}.*", f"..{path.name}.*"):
            for stale in path.parent.glob(pattern):
                if stale.name.endswith((".tmp", ".old")):
                    _remove(stale)


def recover(journal: Path) -> bool:
    """Roll back the swap ``journal`` records, if a killed run left one; whether there was one.

    The journal is renamed into place complete (:func:`_write_journal`), so one that cannot be read
    was never in place when a rename of the swap ran: it is removed and nothing else is touched.
    """
    if not journal.is_file():
        return False
    try:
        entries = json.loads(journal.read_text(encoding="utf-8"))
    except ValueError:
        entries = []
    _roll_back(entries)
    journal.unlink()
    return True


def _write_journal(journal: Path, entries: list[dict]) -> None:
    """The journal written to a temporary, flushed to disk and renamed: it exists complete or not at all."""
    tmp = journal.with_name(journal.name + ".tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as stream:
            json.dump(entries, stream, indent=1)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, journal)
    finally:
        tmp.unlink(missing_ok=True)


def _swap(pairs: list[tuple[Path, Path]], journal: Path) -> None:
    entries = [{"path": str(final), "existed": final.exists()} for final, _ in pairs]
    try:
        _write_journal(journal, entries)
    except OSError as exc:
        raise OutputError(
            f"cannot write the swap journal {journal}; the previous outputs are untouched: {exc}"
        ) from None
    try:
        for final, tmp in pairs:
            if final.exists():
                os.replace(final, _backup(final))
            os.replace(tmp, final)
    except OSError as exc:
        try:
            _roll_back(entries)
            journal.unlink()
        except OSError as second:
            raise OutputError(f"swapping in the outputs failed ({exc}), and so did putting the previous ones back "
                              f"({second}); the next run rolls back by {journal}") from None  # fmt: skip
        raise OutputError(f"swapping in the outputs failed, the previous ones are back in place: {exc}") from None
    try:
        journal.unlink()  # the commit point: from here on the new outputs are the outputs
    except OSError as exc:
        raise OutputError(f"the outputs were swapped in but the journal {journal} cannot be removed, so the next "
                          f"run will put the previous ones back: {exc}") from None  # fmt: skip
    for final, _ in pairs:  # best effort: a copy left over here is swept by the next run
        with suppress(OSError):
            _remove(_backup(final))


@contextmanager
def replaced_together(name: str, files: list[Path], directories: list[Path] = ()) -> Iterator[dict[Path, Path]]:
    """Temporary paths (output → temporary) for ``files`` and empty ``directories``, swapped in together on success.

    ``name`` names the journal (``.<name>.swap.json`` in the outputs' common parent directory).
    """
    outputs = [Path(p) for p in (*files, *directories)]
    as_directory = {Path(p) for p in directories}
    journal = Path(os.path.commonpath([p.resolve().parent for p in outputs])) / f".{name}.swap.json"
    temporaries: dict[Path, Path] = {}
    try:
        journal.with_name(journal.name + ".tmp").unlink(missing_ok=True)  # a journal never put in place
        recover(journal)
        _sweep(outputs)
        for path in outputs:
            path.parent.mkdir(parents=True, exist_ok=True)
            if path in as_directory:
                tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent))
                os.chmod(tmp, 0o777 & ~_umask())
            else:
                fd, name_ = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
                os.close(fd)
                tmp = Path(name_)
                os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's 0600 would outlive the rename
            temporaries[path] = tmp
    except OSError as exc:
        for tmp in temporaries.values():
            _remove(tmp)
        raise OutputError(f"cannot prepare the outputs: {exc}") from None
    try:
        try:
            yield temporaries
        except OSError as exc:  # disk full, permissions: the previous outputs were never touched
            raise OutputError(f"writing the outputs failed, the previous ones are untouched: {exc}") from None
        _swap(list(temporaries.items()), journal)
    finally:
        for tmp in temporaries.values():
            if tmp.exists():
                _remove(tmp)
