"""Parameters declared on rclpy nodes with descriptions, their defaults read from ``config/`` (the
facts each declaration comes from: :mod:`cyborg_common.parameter`).

Every default lives in one YAML per concern under ``config/`` (ROS 2 parameter-file layout,
installed to ``share/cyborg_common/config``). A node names its file and section; values given
on the command line (``-p``, ``--params-file``) override those defaults as usual. Each value is
checked at start-up and a bad one stops the node with a :class:`ParameterError` naming it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from ..arena_frame import ArenaFrame, arena_frame_from_values
from ..config import ConfigError, load_defaults
from ..parameter import ParamSpec, at_least, invalid, specs_of
from ..swarm import DEFAULTS, SwarmDefinition, swarm_from_values

WRONG_TYPE = "has the wrong type"


class ParameterError(ConfigError):
    """A parameter is missing or invalid; the node cannot start."""


def declare_parameters(
    node: Node, specs: Iterable[ParamSpec], defaults: Mapping[str, Any]
) -> dict[str, Any]:
    """Declare each spec on ``node`` with its description and default; return the checked values."""
    values: dict[str, Any] = {}
    for spec in specs:
        if spec.name not in defaults:
            raise ParameterError(
                f"parameter '{spec.name}' has no default in config/ (a bug: add it to the YAML)"
            )
        # dynamic typing, then our own check: ``-p rate:=2`` for a float is accepted, and a wrong
        # type is a ParameterError naming the parameter, not rclpy's traceback
        descriptor = ParameterDescriptor(description=spec.description, dynamic_typing=True)
        default = defaults[spec.name]
        value = conform(
            spec.name, node.declare_parameter(spec.name, default, descriptor).value, default
        )
        if spec.check is not None and not spec.check.passes(value):
            raise ParameterError(invalid(spec.name, value, spec.check.requirement))
        values[spec.name] = value
    return values


def conform(name: str, value: Any, default: Any) -> Any:
    """``value`` with the type of ``default``: integers widen to floats (also in lists); any other
    difference is a ParameterError.
    """
    if isinstance(default, (list, tuple)):
        if not isinstance(value, (list, tuple)):
            raise ParameterError(invalid(name, value, f"a list like {default!r}", WRONG_TYPE))
        items = [_widen(v, default[0]) for v in value] if default else list(value)
        if default and any(_kind(v) != _kind(default[0]) for v in items):
            must = f"a list of {_kind(default[0])}s like {default!r}"
            raise ParameterError(invalid(name, value, must, WRONG_TYPE))
        return items
    value = _widen(value, default)
    if _kind(value) != _kind(default):
        article = "an" if _kind(default)[0] in "aeiou" else "a"
        must = f"{article} {_kind(default)} like its default {default!r}"
        raise ParameterError(invalid(name, value, must, WRONG_TYPE))
    return value


def _kind(value: Any) -> str:
    return (
        "boolean"
        if isinstance(value, bool)
        else "integer"
        if isinstance(value, int)
        else "number"
        if isinstance(value, float)
        else "string"
        if isinstance(value, str)
        else "list"
    )


def _widen(value: Any, default: Any) -> Any:
    return (
        float(value)
        if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool)
        else value
    )


SWARM_PARAMS = (
    ParamSpec("swarm.size", "number of cyborgs, ids 0 .. size-1", at_least(1)),
    ParamSpec("swarm.leader_id", "id of the leader cyborg (the one that knows the goal)"),
    ParamSpec(
        "swarm.body_name_format",
        "mocap rigid-body name of cyborg {id}, a Python format string such as 'cyborg{id:02d}'",
    ),
    ParamSpec("swarm.uwb_anchors", "m, x y of each fixed UWB anchor in the arena frame"),
)


def declare_swarm(node: Node) -> SwarmDefinition:
    """Declare the shared ``swarm.*`` parameters (config/swarm.yaml) and build the definition."""
    values = declare_parameters(node, SWARM_PARAMS, load_defaults(DEFAULTS.file, node.get_name()))
    try:
        return swarm_from_values(values)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


def declare_arena_frame(node: Node) -> ArenaFrame:
    """Declare the shared ``arena_frame.*`` parameters (config/swarm.yaml) and build the frame."""
    values = declare_parameters(
        node, specs_of(ArenaFrame), load_defaults(DEFAULTS.file, node.get_name())
    )
    try:
        return arena_frame_from_values(values)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
