"""Parameter facts, written once (pure: no rclpy).

A core's parameters are the fields of its dataclass. Each field says, with :func:`param`, its
description (unit first), the check its value must pass, and, where it is not the class's
``SECTION`` prefix plus the field name, the name it has in ``config/``;
from that one declaration the node declares its ROS parameters (:func:`specs_of`), the core
builds itself from a config section (:func:`from_values`), and the dataclass validates its values
(:func:`check_fields`, called by its ``__post_init__``), so a value is checked in one place
whichever way it arrives. Checks that relate two fields stay in the ``__post_init__``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import MISSING, Field, dataclass, field, fields
from typing import Any, TypeVar

__all__ = [
    "FINITE",
    "NON_NEGATIVE",
    "POSITIVE",
    "POSITIVE_OR_INFINITE",
    "UNIT_INTERVAL",
    "Check",
    "ParamSpec",
    "at_least",
    "check_fields",
    "config_name",
    "fixed_changes",
    "from_values",
    "in_range",
    "invalid",
    "one_of",
    "param",
    "specs_of",
    "to_values",
]

T = TypeVar("T")


@dataclass(frozen=True)
class Check:
    """A condition on a value and what it demands, for the error message (e.g. "> 0"), and the
    closed range of numbers it lies in, where it has one (what ``ros2 param describe`` shows; an
    open end, as of "> 0", is left to the test)."""

    test: Callable[[Any], bool]
    requirement: str
    bounds: tuple[float, float] | None = None

    def passes(self, value: Any) -> bool:
        """Whether ``value`` meets it (a value of the wrong type does not)."""
        try:
            return bool(self.test(value))
        except (TypeError, ValueError):
            return False


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


POSITIVE = Check(lambda v: _number(v) and v > 0, "> 0", (0.0, math.inf))
POSITIVE_OR_INFINITE = Check(
    lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0,
    "> 0 (or .inf)",
    (0.0, math.inf),
)
NON_NEGATIVE = Check(lambda v: _number(v) and v >= 0, ">= 0", (0.0, math.inf))
FINITE = Check(_number, "finite")
UNIT_INTERVAL = Check(lambda v: _number(v) and 0 < v <= 1, "in (0, 1]", (0.0, 1.0))


def in_range(lo: float, hi: float, closed_low: bool = True, closed_high: bool = True) -> Check:
    """A number in [lo, hi], with open ends where asked."""

    def test(v: Any) -> bool:
        return (
            _number(v)
            and (lo <= v if closed_low else lo < v)
            and (v <= hi if closed_high else v < hi)
        )

    return Check(
        test,
        f"in {'[' if closed_low else '('}{lo:g}, {hi:g}{']' if closed_high else ')'}",
        (lo, hi),
    )


def at_least(lo: int) -> Check:
    """An integer (a whole number) >= ``lo``."""
    return Check(
        lambda v: _number(v) and float(v).is_integer() and v >= lo,
        f"an integer >= {lo}",
        (lo, math.inf),
    )


def one_of(*choices: Any) -> Check:
    """One of the given values."""
    return Check(lambda v: v in choices, "one of " + ", ".join(map(str, choices)))


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter a node declares: its name, description, (optional) check, and whether
    an operator may set it while the node runs (``live``; the others are read-only)."""

    name: str
    description: str
    check: Check | None = None
    live: bool = False


def param(
    description: str,
    check: Check | None = None,
    *,
    name: str | None = None,
    default: Any = MISSING,
    live: bool = False,
) -> Any:
    """A dataclass field that is a parameter: ``description`` (unit first, as 'm/s: ...'), its
    ``check``, its ``name`` in config/ when that is not the section prefix plus the field name,
    and whether it may be set while the node runs (``live``: the core can be retuned with it).
    """
    metadata = {"description": description, "check": check, "name": name, "live": live}
    return (
        field(metadata=metadata)
        if default is MISSING
        else field(default=default, metadata=metadata)
    )


def _parameters(cls: type) -> list[Field]:
    return [f for f in fields(cls) if "description" in f.metadata]


def config_name(cls: type, f: Field) -> str:
    """The field's parameter name: its own, or the class's ``SECTION`` prefix + its field name."""
    return f.metadata.get("name") or getattr(cls, "SECTION", "") + f.name


def specs_of(cls: type) -> tuple[ParamSpec, ...]:
    """The node's declarations of ``cls``'s parameters, with their checks (which ``cls`` applies
    itself when built)."""
    return tuple(
        ParamSpec(
            config_name(cls, f), f.metadata["description"], f.metadata["check"], f.metadata["live"]
        )
        for f in _parameters(cls)
    )


def from_values(cls: type[T], values: Mapping[str, Any], **derived: Any) -> T:
    """``cls`` from parameter values (by each field's parameter name) and the ``derived`` fields
    that are no parameters; ValueError names what is missing or bad.
    """
    kwargs = dict(derived)
    missing = []
    for f in _parameters(cls):
        key = config_name(cls, f)
        if key in values:
            kwargs[f.name] = values[key]
        elif f.default is MISSING and f.default_factory is MISSING:
            missing.append(key)
    if missing:
        raise ValueError(f"parameters missing: {', '.join(missing)}")
    return cls(**kwargs)


def to_values(obj: Any) -> dict[str, Any]:
    """The parameter values (by parameter name) that :func:`from_values` builds ``obj`` from;
    tuples as lists, as a parameter file or ``-p`` gives them."""
    cls = type(obj)
    values = {}
    for f in _parameters(cls):
        value = getattr(obj, f.name)
        values[config_name(cls, f)] = list(value) if isinstance(value, tuple) else value
    return values


def fixed_changes(old: Any, new: Any) -> list[str]:
    """The fields of a core's parameters that differ between ``old`` and ``new`` but may not
    change while it runs (all but the ``live`` parameters, derived fields too)."""
    return [
        config_name(type(old), f) if "description" in f.metadata else f.name
        for f in fields(old)
        if not f.metadata.get("live") and getattr(old, f.name) != getattr(new, f.name)
    ]


def invalid(name: str, value: Any, requirement: str, why: str = "is invalid") -> str:
    """What is wrong with parameter ``name`` = ``value``, which must be ``requirement``; a
    boolean where none belongs is most often an unquoted y or n (booleans to rcl)."""
    hint = " (unquoted y, n, yes, no, on, off are booleans in a parameter file: quote it)"
    return f"parameter '{name}' = {value!r} {why}: must be {requirement}" + (
        hint if isinstance(value, bool) else ""
    )


def check_fields(obj: Any) -> None:
    """ValueError naming the first parameter field of ``obj`` whose value fails its check."""
    cls = type(obj)
    for f in _parameters(cls):
        check: Check | None = f.metadata["check"]
        value = getattr(obj, f.name)
        if check is not None and not check.passes(value):
            raise ValueError(invalid(config_name(cls, f), value, check.requirement))
