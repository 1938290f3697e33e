"""``dvc.yaml`` deps say what each stage really uses: no imported project file is missing, none is extra.

A missing one means an edit that changes a stage's outputs would not rerun it; an extra one
means an edit that cannot change them reruns it anyway (the report's own modules rerun only the
report). The imports are read from the source (:mod:`stage_imports`), independently of dvc.yaml.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from stage_imports import import_closure, loaded_sections

ROOT = Path(__file__).resolve().parents[1]
STAGES = yaml.safe_load((ROOT / "dvc.yaml").read_text(encoding="utf-8"))["stages"]


def script_of(stage: dict) -> Path:
    """The ``stages/<name>.py`` a stage's command runs."""
    words = stage["cmd"].split()
    return ROOT / words[words.index("python") + 1]


def code_deps(stage: dict) -> list[Path]:
    """The stage's deps under ``src/`` and ``stages/`` (data deps are checked by DVC itself)."""
    return [ROOT / d for d in stage["deps"] if d.startswith(("src/", "stages/"))]


def covered(file: Path, deps: list[Path]) -> bool:
    return any(file == d or d in file.parents for d in deps)


@pytest.mark.parametrize("name", sorted(STAGES))
def test_every_imported_project_file_is_a_dep(name):
    stage = STAGES[name]
    missing = sorted(str(f.relative_to(ROOT)) for f in import_closure(ROOT, script_of(stage))
                     if not covered(f, code_deps(stage)))  # fmt: skip
    assert not missing, f"dvc.yaml stage {name} imports files its deps do not cover: {missing}"


@pytest.mark.parametrize("name", sorted(STAGES))
def test_no_dep_is_code_the_stage_never_imports(name):
    stage = STAGES[name]
    closure = import_closure(ROOT, script_of(stage))
    extra = []
    for dep in code_deps(stage):
        modules = [dep] if dep.is_file() else sorted(dep.rglob("*.py"))
        extra += [str(m.relative_to(ROOT)) for m in modules if m.suffix == ".py" and m not in closure]
    assert not extra, f"dvc.yaml stage {name} depends on code it never imports: {extra}"


@pytest.mark.parametrize("name", sorted(STAGES))
def test_every_section_a_stage_loads_is_a_tracked_param(name):
    """A stage reading a section DVC does not track would not rerun when that section changes."""
    tracked = {p.split(".")[0] for p in STAGES[name].get("params", [])}
    untracked = loaded_sections(script_of(STAGES[name])) - tracked - {"parallel"}  # parallel: where, not what
    assert not untracked, f"dvc.yaml stage {name} reads params sections it does not track: {sorted(untracked)}"


def test_the_closure_follows_imports_inside_functions(tmp_path):
    """The import reader on a hand-made tree: a lazy import and a package ``__init__`` are both found."""
    pkg = tmp_path / "src" / "holigrasp" / "sub"
    pkg.mkdir(parents=True)
    (tmp_path / "src" / "holigrasp" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "lazy.py").write_text("X = 1\n")
    (pkg / "unused.py").write_text("Y = 2\n")
    (tmp_path / "stages").mkdir()
    script = tmp_path / "stages" / "s.py"
    script.write_text("import json\n\ndef f():\n    from holigrasp.sub import lazy\n    return lazy.X\n")
    names = {p.relative_to(tmp_path).as_posix() for p in import_closure(tmp_path, script)}
    assert names == {"stages/s.py", "src/holigrasp/__init__.py", "src/holigrasp/sub/__init__.py",
                     "src/holigrasp/sub/lazy.py"}  # fmt: skip
