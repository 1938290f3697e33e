"""Intake: new recordings and demonstrations from an inbox folder into ``data/external/``, or into quarantine.

The inbox (``retrain.inbox``) takes three kinds of file:

* ``*.mcap`` recordings, each named in the inbox's ``labels.yaml`` (the format of
  ``render.mcap.labels``: ``kitchen_mug.mcap: {category: mug}``) or already in that labels file;
* ``labels.yaml`` itself, consumed with the recordings it names;
* ``*.parquet`` / ``*.csv`` demonstration files in the schema of ``data/external/README.md``.

Every file is checked with the project's own ingest code before it is taken: a recording is read
in full by :func:`holigrasp.io.ingest.check_recordings` with the configured topics (truncation, bad
CRCs the reader catches, missing topics, unknown encodings, unpaired frames, an unknown category),
a demonstrations file by :func:`holigrasp.grasping.demos.read_recorded` (readable, the required
columns) and its captures must exist in ``data/raw/captures.parquet``; the row-by-row geometric
checks run in the ``demonstrate`` stage, which needs the segmented clouds. A good recording moves
into ``render.mcap.directory`` and its label joins ``render.mcap.labels``; good demonstrations join
``demonstrate.file`` (their grasp ids prefixed with the file's stem where missing). A bad file moves
to ``retrain.quarantine`` with ``<name>.reason.txt`` beside it.

A file is taken only once it has not been modified for ``retrain.settle_s`` seconds, and names
that copy tools use while writing (hidden files, ``*.part``, ``*.tmp``, ``*.crdownload``) are left
alone, so a half-copied file is never taken; every write into ``data/external/`` goes to a
temporary name first and is renamed into place (:func:`holigrasp.io.atomic.atomic_path`).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd
import yaml

from holigrasp.catalogue.catalogue import Catalogue
from holigrasp.grasping.demos import DemoInputError, read_recorded
from holigrasp.io.atomic import atomic_path
from holigrasp.io.ingest import IngestError, check_recordings, load_labels
from holigrasp.io.mcap_capture import McapInputError
from holigrasp.schema.base import ParamsError
from holigrasp.schema.render import McapSourceParams
from holigrasp.schema.retrain import RetrainParams

LABELS = "labels.yaml"
IN_PROGRESS = (".part", ".tmp", ".crdownload", ".partial")
DEMO_SUFFIXES = (".parquet", ".csv")
STAGING = ".intake"  # inside the inbox: a settled file is renamed here, checked, then taken or quarantined


@dataclass
class IntakeReport:
    """What one intake did: files taken, files quarantined with the reason, files left to settle."""

    accepted: list[str] = field(default_factory=list)
    quarantined: dict[str, str] = field(default_factory=dict)
    waiting: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"accepted": self.accepted, "quarantined": self.quarantined, "waiting": self.waiting,
                "notes": self.notes}  # fmt: skip


def _settled(path: Path, settle_s: float, now: float) -> bool:
    """The file is not being written: not an in-progress name, unmodified for ``settle_s`` seconds."""
    if path.name.startswith(".") or path.name.lower().endswith(IN_PROGRESS):
        return False
    return now - path.stat().st_mtime >= settle_s


def _inbox_name(message: str) -> str:
    """A message about a staged file, naming it where the user put it (the inbox)."""
    return message.replace(f"{os.sep}{STAGING}{os.sep}", os.sep)


def _copy_in(source: Path, destination: Path) -> None:
    """Copy ``source`` to ``destination`` under a temporary name, rename it into place, then remove ``source``."""
    with atomic_path(destination) as tmp:
        shutil.copyfile(source, tmp)
    source.unlink()


def quarantine(path: Path, reason: str, folder: Path) -> Path:
    """Move ``path`` into ``folder`` (a UTC stamp added if the name is taken) with ``<name>.reason.txt``."""
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / path.name
    if target.exists():
        stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%fZ")
        target = folder / f"{path.stem}.{stamp}{path.suffix}"
    shutil.move(str(path), target)
    target.with_name(target.name + ".reason.txt").write_text(reason.rstrip() + "\n", encoding="utf-8")
    return target


@dataclass(frozen=True)
class IntakeSettings:
    """The parts of ``params.yaml`` the intake reads: ``retrain``, ``render.mcap``, ``demonstrate.file``."""

    retrain: RetrainParams
    mcap: McapSourceParams
    demo_file: str
    render_source: str = "mcap"
    demo_source: str = "file"

    @classmethod
    def load(cls, path: Path) -> IntakeSettings:
        """Those sections alone, validated (an error elsewhere in the file is the failing stage's to report)."""
        try:
            raw = yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {}
            retrain, mcap = raw["retrain"], raw["render"]["mcap"]
            return cls(RetrainParams.model_validate(retrain), McapSourceParams.model_validate(mcap),
                       str(raw["demonstrate"]["file"]), str(raw["render"]["source"]),
                       str(raw["demonstrate"]["source"]))  # fmt: skip
        except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
            raise ParamsError(f"{path}: the retrain flow needs valid retrain, render.mcap and demonstrate.file: "
                              f"{exc}") from None  # fmt: skip


def check_recording(path: Path, label: dict[str, str], mcap: McapSourceParams, catalogue: Catalogue) -> None:
    """Read ``path`` in full as the ``render`` stage would (its topics, its label); raise with the reason if unusable."""
    with tempfile.TemporaryDirectory(prefix="holigrasp-intake-") as staging:
        staged = Path(staging)
        (staged / path.name).symlink_to(path.resolve())
        (staged / LABELS).write_text(yaml.safe_dump({path.name: label}), encoding="utf-8")
        staged_params = mcap.model_copy(update={"directory": str(staged), "labels": str(staged / LABELS)})
        try:
            check_recordings(staged_params, catalogue)
        except (McapInputError, IngestError) as exc:
            raise IngestError(str(exc).replace(str(staged), str(path.parent))) from None


def check_demonstrations(path: Path, known_captures: set[str] | None) -> pd.DataFrame:
    """The demonstrations file read and checked (columns, known captures); its rows."""
    frame = read_recorded(path)
    if known_captures is not None:
        unknown = sorted(set(frame.capture_id.astype(str)) - known_captures)
        if unknown:
            shown = ", ".join(unknown[:5]) + (" …" if len(unknown) > 5 else "")
            raise DemoInputError(f"{path}: {len(unknown)} capture id(s) not in data/raw/captures.parquet: {shown}")
    if "grasp_id" not in frame.columns:
        frame.insert(0, "grasp_id", [f"{path.stem}_row{i:05d}" for i in range(len(frame))])
    if frame.grasp_id.duplicated().any():
        raise DemoInputError(f"{path}: repeated grasp_id {frame.grasp_id[frame.grasp_id.duplicated()].iloc[0]!r}")
    return frame


def _write_table(frame: pd.DataFrame, path: Path) -> None:
    with atomic_path(path) as tmp:
        if path.suffix.lower() == ".csv":
            frame.to_csv(tmp, index=False)
        else:
            frame.to_parquet(tmp, index=False)


def intake(root: Path, settings: IntakeSettings, catalogue: Catalogue, now: float | None = None) -> IntakeReport:
    """Take every settled file of the inbox into ``data/external/`` or quarantine (module docstring).

    A settled file is first renamed into the inbox's hidden ``.intake/`` folder, so what is checked is
    what is taken (a writer still holding the old name cannot change it in between). A recording
    without a label waits in the inbox for one, reported in ``waiting``; the inbox ``labels.yaml``
    keeps the entries of recordings not yet arrived.
    """
    inbox, jail = root / settings.retrain.inbox, root / settings.retrain.quarantine
    report = IntakeReport()
    if not inbox.is_dir():
        return report
    now = time.time() if now is None else now
    for left in sorted((inbox / STAGING).glob("*")):  # an interrupted intake's files go back to the inbox first
        os.replace(left, inbox / left.name)
    files = sorted(p for p in inbox.iterdir() if p.is_file())
    ready = [p for p in files if _settled(p, settings.retrain.settle_s, now)]
    report.waiting = [p.name for p in files if p not in ready]
    mcap = settings.mcap
    labels_path, recordings_dir = root / mcap.labels, root / mcap.directory
    known_labels = load_labels(labels_path, catalogue) if labels_path.is_file() else {}
    inbox_labels: dict = {}
    labels_file = inbox / LABELS
    if labels_file in ready:
        try:
            inbox_labels = load_labels(labels_file, catalogue)
        except IngestError as exc:
            report.quarantined[LABELS] = str(exc)
            quarantine(labels_file, str(exc), jail)
    staging = inbox / STAGING
    staging.mkdir(exist_ok=True)
    new_labels = {}
    for path in (p for p in ready if p.suffix.lower() == ".mcap"):
        label = inbox_labels.get(path.name, known_labels.get(path.name))
        if label is None:
            report.waiting.append(f"{path.name} (no entry in {LABELS} yet)")
            continue
        staged = staging / path.name
        os.replace(path, staged)
        try:
            if (recordings_dir / path.name).exists():
                raise IngestError(f"{path}: a recording of this name is already in {recordings_dir}")
            check_recording(staged, label, mcap, catalogue)
        except IngestError as exc:
            reason = _inbox_name(str(exc))
            report.quarantined[path.name] = reason
            quarantine(staged, reason, jail)
            continue
        _copy_in(staged, recordings_dir / path.name)
        new_labels[path.name] = label
        report.accepted.append(path.name)
    if new_labels:
        merged = {**known_labels, **new_labels}
        with atomic_path(labels_path) as tmp:
            tmp.write_text(yaml.safe_dump(dict(sorted(merged.items())), sort_keys=True), encoding="utf-8")
    if inbox_labels and labels_file.exists():
        done = set(new_labels) | set(report.quarantined)
        pending = {name: entry for name, entry in inbox_labels.items() if name not in done}
        if pending:  # recordings named here that have not arrived (or settled): keep their labels
            with atomic_path(labels_file) as tmp:
                tmp.write_text(yaml.safe_dump(pending, sort_keys=True), encoding="utf-8")
        else:
            labels_file.unlink()
    demos = [p for p in ready if p.suffix.lower() in DEMO_SUFFIXES]
    staged_demos = []
    for path in demos:
        os.replace(path, staging / path.name)
        staged_demos.append(staging / path.name)
    _take_demonstrations(staged_demos, root, root / settings.demo_file, jail, report)
    if new_labels and settings.render_source != "mcap":
        report.notes.append(f"render.source is {settings.render_source!r}: the new recordings are kept in "
                            f"{mcap.directory} but not learnt from until render.source: mcap")  # fmt: skip
    if any(name in report.accepted for name in (p.name for p in demos)) and settings.demo_source != "file":
        report.notes.append(f"demonstrate.source is {settings.demo_source!r}: the new demonstrations are kept in "
                            f"{settings.demo_file} but not learnt from until demonstrate.source: file")  # fmt: skip
    return report


def _take_demonstrations(paths: list[Path], root: Path, target: Path, jail: Path, report: IntakeReport) -> None:
    """Append each good demonstrations file to ``target`` (``demonstrate.file``); quarantine the others."""
    if not paths:
        return
    captures_path = root / "data" / "raw" / "captures.parquet"
    known = set(pd.read_parquet(captures_path, columns=["capture_id"]).capture_id) if captures_path.is_file() else None
    existing = read_recorded(target) if target.is_file() else None
    for path in paths:
        try:
            frame = check_demonstrations(path, known)
            if existing is not None:
                if "grasp_id" not in existing.columns:
                    existing.insert(0, "grasp_id", [f"row{i:05d}" for i in range(len(existing))])
                clash = sorted(set(existing.grasp_id) & set(frame.grasp_id))
                if clash:
                    raise DemoInputError(f"{path}: grasp_id {clash[0]!r} is already in {target}")
        except DemoInputError as exc:
            report.quarantined[path.name] = _inbox_name(str(exc))
            quarantine(path, report.quarantined[path.name], jail)
            continue
        existing = frame if existing is None else pd.concat([existing, frame], ignore_index=True)
        _write_table(existing, target)
        path.unlink()
        report.accepted.append(path.name)
