"""What every ``params.yaml`` section shares: strict frozen models, the error message, the loader.

Every key has a type and, where it matters, an allowed range. An unknown key, a value of the
wrong type or one out of range raises :class:`ParamsError` naming the file, the dotted key,
the value and what is allowed, e.g.::

    params.yaml: render.sensor.axial_noise_a = -0.1: must be >= 0
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Annotated, Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from holigrasp.errors import InputError

NonNeg = Annotated[float, Field(ge=0.0)]
Prob = Annotated[float, Field(ge=0.0, le=1.0)]


class Section(BaseModel):
    """A strict, frozen section of ``params.yaml``: unknown keys and wrong types are errors."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Range(Section):
    """A closed interval ``[low, high]`` something is sampled from uniformly."""

    low: float
    high: float

    @model_validator(mode="after")
    def _ordered(self) -> Range:
        if self.low > self.high:
            raise ValueError(f"low ({self.low}) must not exceed high ({self.high})")
        return self


class ParamsError(InputError, ValueError):
    """``params.yaml`` is invalid; the message names the file, key, value and allowed range."""


def _describe(error: dict, raw: dict, prefix: tuple) -> str:
    if error["loc"] and error["loc"][-1] == "[key]":  # a mapping's key is wrong (pydantic's loc ends in it): name it
        where = ".".join(str(p) for p in prefix + tuple(error["loc"][:-2]))
        return f"{where}: key {error['loc'][-2]!r}: {error['msg']}"
    key = ".".join(str(p) for p in prefix + tuple(error["loc"]))
    value = raw
    for part in error["loc"]:
        if isinstance(value, dict):
            value = value.get(part, "<missing>")
        elif isinstance(value, list) and isinstance(part, int) and part < len(value):
            value = value[part]
        else:
            value = "<missing>"
    kind = error["type"]
    ctx = error.get("ctx", {})
    if kind == "extra_forbidden":
        return f"{key}: unknown key"
    if kind == "missing":
        return f"{key}: missing"
    bounds = {"greater_than_equal": ">=", "greater_than": ">", "less_than_equal": "<=", "less_than": "<"}
    if kind in bounds:
        limit = next(iter(ctx.values()))
        return f"{key} = {value!r}: must be {bounds[kind]} {limit}"
    return f"{key} = {value!r}: {error['msg']}"


def validate(model: type[BaseModel], raw: object, source: str, prefix: tuple = ()) -> Any:
    """``raw`` validated as ``model``; a :class:`ParamsError` lists every wrong key (dotted from ``prefix``)."""
    if not isinstance(raw, dict):
        where = ".".join(prefix) or "the file"
        raise ParamsError(f"{source}: {where}: expected a mapping, got {type(raw).__name__}")
    try:
        return model.model_validate(raw)
    except ValidationError as exc:
        raise ParamsError(f"{source}: " + "; ".join(_describe(e, raw, prefix) for e in exc.errors())) from None


def read_yaml(path: str | Path) -> object:
    """``params.yaml`` read with the safe YAML loader (a :class:`ParamsError` if it cannot be)."""
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ParamsError(f"{path}: cannot read: {exc}") from exc


def load_sections(path: str | Path, **models: type[Section]) -> SimpleNamespace:
    """The named sections of ``params.yaml``, each validated by its model, as attributes.

    ``load_sections(p, render=RenderParams).render`` is the validated ``render`` section.

    A section whose model has defaults for every key may be absent (it takes them); any other
    missing section is an error naming it.
    """
    raw = read_yaml(path)
    if not isinstance(raw, dict):
        raise ParamsError(f"{path}: expected a mapping of stage sections, got {type(raw).__name__}")
    sections = {}
    for name, model in models.items():
        if name not in raw and any(f.is_required() for f in model.model_fields.values()):
            raise ParamsError(f"{path}: {name}: missing")
        sections[name] = validate(model, raw.get(name, {}), str(path), (name,))
    return SimpleNamespace(**sections)
