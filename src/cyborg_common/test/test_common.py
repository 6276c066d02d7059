"""cyborg_common's pure parts: the swarm definition and the defaults loader."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import ClassVar

import pytest

from cyborg_common.arena_frame import ArenaFrame
from cyborg_common.config import load_defaults, params_file_values
from cyborg_common.contract import Role
from cyborg_common.parameter import (
    POSITIVE,
    ParamSpec,
    check_fields,
    from_values,
    in_range,
    param,
    specs_of,
)
from cyborg_common.ros.node_parameters import ParameterError, conform
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.topic_check import measured_rate


def test_paper_swarm_from_config():
    d = load_defaults("swarm.yaml", "any_node")
    swarm = SwarmDefinition(
        size=d["swarm.size"],
        leader_id=d["swarm.leader_id"],
        body_name_format=d["swarm.body_name_format"],
    )
    assert swarm.size == 20
    assert swarm.bodies[0] == "cyborg00" and swarm.bodies[-1] == "cyborg19"
    assert swarm.role(0) is Role.LEADER and swarm.role(5) is Role.FOLLOWER
    assert swarm.follower_ids == list(range(1, 20))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(size=0), "at least 1"),
        (dict(size=3, leader_id=3), "leader_id"),
        (dict(size=3, body_name_format="cyborg"), "duplicate"),
        (dict(size=3, body_name_format="cy{name}"), "must format"),
        (dict(size=3, body_name_format="a/{id}"), "unfit"),
    ],
)
def test_bad_swarm_definitions_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SwarmDefinition(**kwargs)


def test_defaults_section_overrides_wildcard(tmp_path, monkeypatch):
    (tmp_path / "x.yaml").write_text(
        "/**:\n  ros__parameters:\n    a: 1\n    g: {b: 2}\n"
        "my_node:\n  ros__parameters:\n    a: 5\n    g: {c: 3.5}\n"
    )
    monkeypatch.setenv("CYBORG_CONFIG_DIR", str(tmp_path))
    assert load_defaults("x.yaml", "my_node") == {"a": 5, "g.b": 2, "g.c": 3.5}
    assert load_defaults("x.yaml", "other") == {"a": 1, "g.b": 2}


def test_a_parameter_file_reads_booleans_as_rcl_does(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(
        "/**:\n  ros__parameters:\n    a: y\n    b: N\n    c: \"y\"\n    d: 'no'\n"
        "    e: yes\n    f: yesterday\n    g: [y, n]\n"
    )
    assert params_file_values(f, "any") == {
        "a": True,
        "b": False,
        "c": "y",
        "d": "no",
        "e": True,
        "f": "yesterday",
        "g": [True, False],
    }


def test_a_boolean_where_a_string_belongs_is_refused_with_the_quoting_hint():
    with pytest.raises(ParameterError, match=r"must be a string .*unquoted y, n.*quote it"):
        conform("arena_frame.up", True, "z")
    with pytest.raises(ValueError, match=r"must be one of .*quote it"):
        ArenaFrame(bounds=(0, 1, 0, 1), origin=(0, 0, 0), yaw=0.0, up=True, name="arena")  # type: ignore[arg-type]


def test_parameter_facts_declare_build_and_check_a_core_from_one_declaration():
    LIMIT = in_range(0, 2.5, closed_low=False)

    @dataclass(frozen=True)
    class Core:
        SECTION: ClassVar[str] = "core."
        rate: float = param("Hz, how often", POSITIVE, live=True)
        limit: float = param("V, how much", LIMIT, name="safety.limit")
        dt: float = 0.1  # derived, no parameter

        def __post_init__(self) -> None:
            check_fields(self)

    assert specs_of(Core) == (
        ParamSpec("core.rate", "Hz, how often", POSITIVE, live=True),
        ParamSpec("safety.limit", "V, how much", LIMIT),
    )
    # the closed range each check lies in, as ROS tools show it (the open end is the check's)
    assert (POSITIVE.bounds, LIMIT.bounds) == ((0.0, math.inf), (0, 2.5))
    values = {"core.rate": 20, "safety.limit": 0.5, "core.unrelated": 1, "rate": 99}
    assert from_values(Core, values, dt=0.05) == Core(20, 0.5, 0.05)
    with pytest.raises(ValueError, match=r"parameters missing: safety.limit"):
        from_values(Core, {"core.rate": 1.0})
    with pytest.raises(
        ValueError, match=re.escape("'safety.limit' = 3.0 is invalid: must be in (0, 2.5]")
    ):
        from_values(Core, {**values, "safety.limit": 3.0})
    with pytest.raises(ValueError, match=r"'core.rate' = 'fast' is invalid: must be > 0"):
        Core("fast", 1.0)


@pytest.mark.parametrize(
    "value, default, expected",
    [
        (2, 1.0, 2.0),
        (2.5, 1.0, 2.5),
        (3, 0, 3),
        (True, False, True),
        ("paper", "open", "paper"),
        ([0, 3], [0.0, 1.0], [0.0, 3.0]),
        ((1.5, 2.0), [0.0], [1.5, 2.0]),
    ],
)
def test_conform_widens_integers_to_the_defaults_float(value, default, expected):
    def types(v):
        return [type(x) for x in v] if isinstance(v, list) else [type(v)]

    got = conform("p", value, default)
    assert got == expected and types(got) == types(expected)


@pytest.mark.parametrize(
    "value, default, message",
    [
        (1.5, 0, "'p' = 1.5 has the wrong type: must be an integer like its default 0"),
        (1, True, "must be a boolean"),
        (2.0, "paper", "must be a string"),
        ("x", 1.0, "must be a number"),
        (1.0, [0.0, 1.0], "must be a list like [0.0, 1.0]"),
        (["a"], [0.0], "must be a list of numbers like [0.0]"),
    ],
)
def test_conform_refuses_a_wrong_type_naming_the_parameter(value, default, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        conform("p", value, default)


def test_topic_rate_is_measured_from_the_first_message_over_the_window():
    # 40 Hz for 3 s, starting 0.4 s after subscribing: the wait is not silence, and
    # messages after the window are not counted.
    arrivals = [0.4 + k / 40 for k in range(120)]
    assert measured_rate(arrivals, window=1.5) == pytest.approx(40.0)
    assert measured_rate([], window=1.5) == 0.0
    assert measured_rate([2.0], window=2.0) == 0.5
