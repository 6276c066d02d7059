"""Parameters declared on rclpy nodes with descriptions, their defaults read from ``config/`` (the
facts each declaration comes from: :mod:`cyborg_common.parameter`).

Every default lives in one YAML per concern under ``config/`` (ROS 2 parameter-file layout,
installed to ``share/cyborg_common/config``). A node names its file and section; values given
on the command line (``-p``, ``--params-file``) override those defaults as usual. Each value is
checked at start-up and a bad one stops the node with a :class:`ParameterError` naming it.

Each is declared with its description and the range its check has (what ``ros2 param describe``
shows); all are read-only but the ones a core marks ``live``, which a node may take while it runs
(:class:`LiveParameters`): a set is checked as at start-up and refused with the reason.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterable, Mapping
from typing import Any, Generic, TypeVar

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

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
        default = defaults[spec.name]
        # declared open, checked by our own checks (their errors name the requirement), then
        # described fully: range and read-only
        plain = ParameterDescriptor(description=spec.description, dynamic_typing=True)
        value = conform(spec.name, node.declare_parameter(spec.name, default, plain).value, default)
        if spec.check is not None and not spec.check.passes(value):
            raise ParameterError(invalid(spec.name, value, spec.check.requirement))
        node.set_descriptor(spec.name, descriptor_of(spec, default))
        values[spec.name] = value
    return values


def descriptor_of(spec: ParamSpec, default: Any) -> ParameterDescriptor:
    """What ROS tools show of a parameter: its description, its range (of an integer or a
    floating-point one, whose check has bounds) and whether it is read-only. Dynamic typing,
    then our own check: ``-p rate:=2`` for a float is accepted, and a wrong type is a
    ParameterError naming the parameter, not rclpy's traceback."""
    descriptor = ParameterDescriptor(
        description=spec.description, dynamic_typing=True, read_only=not spec.live
    )
    bounds = spec.check.bounds if spec.check is not None else None
    if bounds is not None and not isinstance(default, bool):
        lo, hi = bounds
        if isinstance(default, int):
            top = sys.maxsize if math.isinf(hi) else int(hi)
            descriptor.integer_range = [IntegerRange(from_value=int(lo), to_value=top, step=0)]
        elif isinstance(default, float):
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)
            ]
    return descriptor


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


T = TypeVar("T")


class LiveParameters(Generic[T]):
    """The ``live`` parameters of ``specs`` on ``node``, taken while it runs: a set (one or
    several at once) is conformed and checked as at start-up, then ``rebuild`` makes the core's
    new values from all of them (its own checks, e.g. one range below another: ValueError), and
    ``apply`` hands those to the core for its next round. A refused set changes nothing and says
    why; a parameter not among them is refused as read-only (rclpy refuses it first)."""

    def __init__(
        self,
        node: Node,
        specs: Iterable[ParamSpec],
        values: Mapping[str, Any],
        rebuild: Callable[[dict[str, Any]], T],
        apply: Callable[[T], None],
    ):
        self.specs = {s.name: s for s in specs if s.live}
        self.values = dict(values)
        self.rebuild, self.apply = rebuild, apply
        self.node = node
        node.add_on_set_parameters_callback(self._on_set)

    def _on_set(self, parameters: list[Parameter]) -> SetParametersResult:
        values = dict(self.values)
        try:
            for p in parameters:
                spec = self.specs.get(p.name)
                if spec is None:
                    if p.name in self.values:
                        raise ParameterError(f"parameter '{p.name}' cannot change while running")
                    continue  # not ours (use_sim_time, ...)
                value = conform(p.name, p.value, self.values[p.name])
                if spec.check is not None and not spec.check.passes(value):
                    raise ParameterError(invalid(p.name, value, spec.check.requirement))
                values[p.name] = value
            built = self.rebuild(values)
        except (ParameterError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.values = values
        self.apply(built)
        changed = ", ".join(f"{p.name}={p.value!r}" for p in parameters if p.name in self.specs)
        if changed:
            self.node.get_logger().info(f"retuned: {changed}")
        return SetParametersResult(successful=True)
