"""The insect model's parameter space, ``config/model_space.yaml``: for every parameter of
:class:`~arena_sim.model.InsectModel`, the range a sensitivity analysis or a declared fit may move
it in and why (the source whose spread it is, or the reason for an assumption), or why it is
fixed (a definition, the hardware). Read and checked here, in one place."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import NamedTuple

import yaml

from cyborg_common.config import ConfigError, config_dir

from .model import InsectModel

KINDS = ("source", "assumption", "fixed")  # what an entry's reason is


class Dimension(NamedTuple):
    """One model parameter's place in the space."""

    name: str  # the InsectModel field (model.<name> in config/arena_sim.yaml)
    kind: str  # one of KINDS
    reason: str  # the source and its spread, the assumption's reason, or why it is fixed
    low: float  # the range, in the parameter's unit (the default twice when fixed)
    high: float


def load_model_space(default: InsectModel, path: Path | None = None) -> dict[str, Dimension]:
    """Every parameter's dimension, by name, from ``path`` (``config/model_space.yaml``);
    ConfigError names an entry that is missing, unknown, without one reason, or whose range is
    not finite, leaves out the ``default`` model's value, or holds a value the model refuses."""
    path = path or config_dir() / "model_space.yaml"
    try:
        entries = (yaml.safe_load(path.read_text()) or {}).get("model_space") or {}
    except (OSError, yaml.YAMLError, AttributeError) as exc:
        raise ConfigError(f"cannot read the model space from {path}: {exc}") from exc
    names = [f.name for f in dataclasses.fields(InsectModel)]
    missing, unknown = set(names) - set(entries), set(entries) - set(names)
    if missing or unknown:
        raise ConfigError(
            f"{path}: every model parameter needs one entry; missing: "
            f"{', '.join(sorted(missing)) or 'none'}; not model parameters: "
            f"{', '.join(sorted(unknown)) or 'none'}"
        )
    return {name: _dimension(name, entries[name], default, path) for name in names}


def _dimension(name: str, entry: object, default: InsectModel, path: Path) -> Dimension:
    value = float(getattr(default, name))
    if not isinstance(entry, dict):
        raise ConfigError(f"{path}: {name} is not a mapping")
    kinds = [k for k in KINDS if k in entry]
    if len(kinds) != 1 or not str(entry[kinds[0]]).strip():
        raise ConfigError(f"{path}: {name} needs exactly one of {', '.join(KINDS)}, with a reason")
    kind = kinds[0]
    if kind == "fixed":
        if "range" in entry:
            raise ConfigError(f"{path}: {name} is fixed, so it has no range")
        return Dimension(name, kind, str(entry[kind]), value, value)
    bounds = entry.get("range")
    if not (isinstance(bounds, list) and len(bounds) == 2):
        raise ConfigError(f"{path}: {name} needs a range [low, high]")
    low, high = (float(b) for b in bounds)
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise ConfigError(f"{path}: {name}'s range [{low:g}, {high:g}] is not a finite interval")
    if not low <= value <= high:
        raise ConfigError(
            f"{path}: {name}'s range [{low:g}, {high:g}] leaves out its default {value:g}"
        )
    for end in (low, high):
        try:
            dataclasses.replace(default, **{name: end})
        except ValueError as exc:
            raise ConfigError(
                f"{path}: {name} = {end:g}, an end of its range, is refused: {exc}"
            ) from exc
    return Dimension(name, kind, str(entry[kind]), low, high)
