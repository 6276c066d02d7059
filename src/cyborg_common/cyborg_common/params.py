"""Parameters declared with descriptions, their defaults read from ``config/``.

Every default lives in one YAML per concern under ``config/`` (ROS 2 parameter-file layout,
installed to ``share/cyborg_common/config``). A node names its file and section; values given
on the command line (``-p``, ``--params-file``) override those defaults as usual. Each value is
checked at start-up and a bad one stops the node with a :class:`ParameterError` naming it.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from .config import ConfigError, load_defaults  # noqa: F401  (load_defaults re-exported for the nodes)
from .swarm import SwarmDefinition, swarm_from_values


class ParameterError(ConfigError):
    """A parameter is missing or invalid; the node cannot start."""


@dataclass(frozen=True)
class ParamSpec:
    name: str
    description: str
    check: Callable[[Any], bool] | None = None
    requirement: str = ""  # what `check` demands, for the error message, e.g. "> 0"


def declare_parameters(node: Node, specs: Iterable[ParamSpec], defaults: Mapping[str, Any]) -> dict[str, Any]:
    """Declare each spec on ``node`` with its description and default; return the checked values."""
    values: dict[str, Any] = {}
    for spec in specs:
        if spec.name not in defaults:
            raise ParameterError(f"parameter '{spec.name}' has no default in config/ (a bug: add it to the YAML)")
        # dynamic typing, then our own check: ``-p rate:=2`` for a float is accepted, and a wrong
        # type is a ParameterError naming the parameter, not rclpy's traceback
        descriptor = ParameterDescriptor(description=spec.description, dynamic_typing=True)
        default = defaults[spec.name]
        value = conform(spec.name, node.declare_parameter(spec.name, default, descriptor).value, default)
        if spec.check is not None and not _passes(spec.check, value):
            raise ParameterError(
                f"parameter '{spec.name}' = {value!r} is invalid: must be {spec.requirement or 'valid'}")
        values[spec.name] = value
    return values


def conform(name: str, value: Any, default: Any) -> Any:
    """``value`` with the type of ``default``: integers widen to floats (also in lists); any other
    difference is a ParameterError."""
    if isinstance(default, (list, tuple)):
        if not isinstance(value, (list, tuple)):
            raise ParameterError(f"parameter '{name}' = {value!r} has the wrong type: must be a list like {default!r}")
        items = [_widen(v, default[0]) for v in value] if default else list(value)
        if default and any(_kind(v) != _kind(default[0]) for v in items):
            raise ParameterError(f"parameter '{name}' = {value!r} has the wrong type: must be a list of "
                                 f"{_kind(default[0])}s like {default!r}")
        return items
    value = _widen(value, default)
    if _kind(value) != _kind(default):
        article = "an" if _kind(default)[0] in "aeiou" else "a"
        raise ParameterError(f"parameter '{name}' = {value!r} has the wrong type: must be {article} "
                             f"{_kind(default)} like its default {default!r}")
    return value


def _kind(v: Any) -> str:
    return "boolean" if isinstance(v, bool) else "integer" if isinstance(v, int) else \
        "number" if isinstance(v, float) else "string" if isinstance(v, str) else "list"


def _widen(v: Any, default: Any) -> Any:
    return float(v) if isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool) else v


def _passes(check: Callable[[Any], bool], value: Any) -> bool:
    try:
        return bool(check(value))
    except (TypeError, ValueError):
        return False


def positive(v: Any) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v) and v > 0


def non_negative(v: Any) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v) and v >= 0


def finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


SWARM_PARAMS = (
    ParamSpec("swarm.size", "number of cyborgs, ids 0 .. size-1", positive, "an integer >= 1"),
    ParamSpec("swarm.leader_id", "id of the leader cyborg (the one that knows the goal)"),
    ParamSpec("swarm.body_name_format",
              "mocap rigid-body name of cyborg {id}, a Python format string such as 'cyborg{id:02d}'"),
)


def declare_swarm(node: Node) -> SwarmDefinition:
    """Declare the shared ``swarm.*`` parameters (config/swarm.yaml) and build the definition."""
    v = declare_parameters(node, SWARM_PARAMS, load_defaults("swarm.yaml", node.get_name()))
    try:
        return swarm_from_values(v)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
