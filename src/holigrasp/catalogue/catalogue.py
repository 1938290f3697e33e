"""Loading and validating the catalogue YAML, and sampling object instances from it.

The catalogue (``objects.yaml`` beside this module) is data; this module checks it (every
colour, material, template, affordance and part it names must exist) and turns a category
plus a seed into a concrete :class:`Instance` with sampled sizes, materials and colours.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from holigrasp.affordances import AFFORDANCES
from holigrasp.catalogue.shapes import TEMPLATES, build_parts
from holigrasp.errors import InputError
from holigrasp.seeding import rng_for

DEFAULT_CATALOGUE = Path(__file__).with_name("objects.yaml")
MATERIALS: tuple[str, ...] = ("glass", "carton", "porcelain", "metal", "plastic", "wood")


class CatalogueError(InputError, ValueError):
    """The catalogue YAML is malformed; the message names the entry at fault."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PartModel(_Strict):
    material: str | list[str]
    palette: list[str] | None = None
    colour: str | None = None  # "same colour as part X"


class CategoryModel(_Strict):
    template: str
    instances: int = Field(ge=0, le=100)
    poses: dict[str, float]
    shape: dict[str, Any]
    parts: dict[str, PartModel]
    affordances: list[str]

    @field_validator("poses")
    @classmethod
    def _poses(cls, v: dict[str, float]) -> dict[str, float]:
        unknown = set(v) - {"upright", "side"}
        if unknown or not v or any(w <= 0 for w in v.values()):
            raise ValueError(f"poses must map 'upright'/'side' to positive weights, got {v}")
        return v


class SurfaceModel(_Strict):
    colour: str
    texture: str


class MaterialModel(_Strict):
    texture: str


class CatalogueModel(_Strict):
    colours: dict[str, tuple[int, int, int]]
    materials: dict[str, MaterialModel]
    surfaces: dict[str, SurfaceModel]
    categories: dict[str, CategoryModel]


@dataclass(frozen=True)
class PartSpec:
    """One part of a sampled instance. ``part_id`` is its value in the part-id image."""

    part_id: int
    name: str
    material: str
    colour: tuple[int, int, int]


@dataclass(frozen=True)
class Instance:
    """A sampled object: category, shape parameters, parts and labels."""

    object_id: str
    category: str
    index: int
    template: str
    shape: dict[str, float | str | bool]
    parts: tuple[PartSpec, ...]
    affordances: frozenset[str]
    poses: dict[str, float] = field(hash=False)

    def meshes(self) -> dict[str, trimesh.Trimesh]:
        """The part meshes in the object frame (metres), in part-id order."""
        return build_parts(self.template, self.shape)

    def shape_json(self) -> str:
        """The shape parameters as canonical JSON (sorted keys) for the object table."""
        return json.dumps(self.shape, sort_keys=True)


@dataclass(frozen=True)
class Catalogue:
    """The validated catalogue."""

    colours: dict[str, tuple[int, int, int]]
    materials: dict[str, str]  # material -> texture family
    surfaces: dict[str, SurfaceModel]
    categories: dict[str, CategoryModel]
    path: Path


def _check_references(model: CatalogueModel) -> None:
    problems = []
    for name in model.materials:
        if name not in MATERIALS:
            problems.append(f"materials.{name}: not one of {MATERIALS}")
    for name, surface in model.surfaces.items():
        if surface.colour not in model.colours:
            problems.append(f"surfaces.{name}.colour: unknown colour {surface.colour!r}")
    for cname, cat in model.categories.items():
        where = f"categories.{cname}"
        if cat.template not in TEMPLATES:
            problems.append(f"{where}.template: unknown template {cat.template!r} (known: {sorted(TEMPLATES)})")
        for aff in cat.affordances:
            if aff not in AFFORDANCES:
                problems.append(f"{where}.affordances: unknown affordance {aff!r}")
        for pname, part in cat.parts.items():
            mats = [part.material] if isinstance(part.material, str) else part.material
            for m in mats:
                if m not in model.materials:
                    problems.append(f"{where}.parts.{pname}.material: unknown material {m!r}")
            if (part.palette is None) == (part.colour is None):
                problems.append(f"{where}.parts.{pname}: give exactly one of palette or colour")
            for c in part.palette or []:
                if c not in model.colours:
                    problems.append(f"{where}.parts.{pname}.palette: unknown colour {c!r}")
            if part.colour is not None and part.colour not in cat.parts:
                problems.append(f"{where}.parts.{pname}.colour: no part named {part.colour!r}")
    if problems:
        raise CatalogueError("invalid catalogue:\n  " + "\n  ".join(problems))


def load_catalogue(path: str | Path = DEFAULT_CATALOGUE) -> Catalogue:
    """Load and validate the catalogue YAML (safe loader).

    Raises
    ------
    CatalogueError
        With the path of every offending entry.
    """
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
        model = CatalogueModel.model_validate(raw)
    except (yaml.YAMLError, ValidationError) as exc:
        raise CatalogueError(f"{path}: {exc}") from exc
    _check_references(model)
    return Catalogue(
        colours=dict(model.colours),
        materials={k: v.texture for k, v in model.materials.items()},
        surfaces=dict(model.surfaces),
        categories=dict(model.categories),
        path=path,
    )


def _sample_value(value: Any, rng: np.random.Generator) -> float | str | bool:
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
        return round(float(rng.uniform(value[0], value[1])), 6)
    return value


def sample_instance(catalogue: Catalogue, category: str, index: int, seed: int) -> Instance:
    """Sample instance ``index`` of ``category``; depends only on (seed, category, index)."""
    cat = catalogue.categories[category]
    rng = rng_for(seed, "catalogue", category, str(index))
    shape = {key: _sample_value(value, rng) for key, value in sorted(cat.shape.items())}
    probe = build_parts(cat.template, shape)
    if list(probe) != list(cat.parts):
        raise CatalogueError(
            f"categories.{category}.parts: template {cat.template!r} builds parts {list(probe)}, "
            f"the catalogue lists {list(cat.parts)}"
        )
    colours: dict[str, tuple[int, int, int]] = {}
    parts = []
    for part_id, (name, spec) in enumerate(cat.parts.items(), start=1):
        mats = [spec.material] if isinstance(spec.material, str) else spec.material
        material = mats[int(rng.integers(len(mats)))]
        if spec.palette is not None:
            colour = catalogue.colours[spec.palette[int(rng.integers(len(spec.palette)))]]
        else:
            colour = colours[spec.colour]  # validated: that part exists and comes first
        colours[name] = tuple(int(c) for c in colour)
        parts.append(PartSpec(part_id, name, material, colours[name]))
    return Instance(
        object_id=f"{category}_{index:02d}",
        category=category,
        index=index,
        template=cat.template,
        shape=shape,
        parts=tuple(parts),
        affordances=frozenset(cat.affordances),
        poses=dict(cat.poses),
    )


def sample_instances(
    catalogue: Catalogue, seed: int, categories: list[str] | None = None, instance_scale: float = 1.0
) -> list[Instance]:
    """All instances of the dataset: ``round(instances * instance_scale)`` per category.

    Parameters
    ----------
    categories : list of str, optional
        Restrict to these categories (the tiny test profile); default all, in catalogue order.
    """
    names = list(catalogue.categories) if categories is None else categories
    unknown = [n for n in names if n not in catalogue.categories]
    if unknown:
        raise CatalogueError(f"unknown categories {unknown}; known: {sorted(catalogue.categories)}")
    out = []
    for name in names:
        count = max(1, round(catalogue.categories[name].instances * instance_scale))
        out.extend(sample_instance(catalogue, name, i, seed) for i in range(count))
    return out
