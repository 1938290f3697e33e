"""The project files a stage command imports, followed transitively (for the ``dvc.yaml`` deps check).

Every ``import`` / ``from ... import`` anywhere in a module counts, at module level or inside a
function (an import made only on one branch is still code the stage may run); a relative import
is an error (none is used, and following one would need the package). ``holigrasp.*``
resolves under ``src/``, ``_common`` / ``_protocol`` under ``stages/``; importing a module also
runs every package ``__init__.py`` above it. Third-party modules are not followed.
"""

from __future__ import annotations

import ast
from pathlib import Path


def module_file(root: Path, name: str) -> Path | None:
    """The project file of module ``name`` (``holigrasp.io.tables``, ``_common``), or None if not ours."""
    if name.startswith("_") and (root / "stages" / f"{name}.py").is_file():
        return root / "stages" / f"{name}.py"
    if name != "holigrasp" and not name.startswith("holigrasp."):
        return None
    base = root / "src" / Path(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imported(root: Path, path: Path) -> set[Path]:
    """Project files imported by the module at ``path``, with the packages above them."""
    found: set[Path] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level > 0:
            raise ValueError(f"{path}:{node.lineno}: a relative import, which this reader does not follow")
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]  # a name may be a submodule
        else:
            continue
        for name in names:
            parts = name.split(".")
            for depth in range(1, len(parts) + 1):  # holigrasp, holigrasp.io, holigrasp.io.tables
                file = module_file(root, ".".join(parts[:depth]))
                if file is not None:
                    found.add(file)
    return found


def import_closure(root: Path, script: Path) -> set[Path]:
    """Every project file that running ``script`` may import (``script`` included), as paths under ``root``."""
    seen, todo = set(), [script]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo.extend(_imported(root, path) - seen)
    return seen


def loaded_sections(script: Path) -> set[str]:
    """The ``params.yaml`` sections a stage script validates: the keywords of its ``stage_params(...)`` calls."""
    tree = ast.parse(script.read_text(encoding="utf-8"), str(script))
    return {keyword.arg for node in ast.walk(tree) if isinstance(node, ast.Call)
            and getattr(node.func, "id", None) == "stage_params" for keyword in node.keywords}  # fmt: skip
