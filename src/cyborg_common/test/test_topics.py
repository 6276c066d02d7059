"""cyborg_common.topics: the graph's names, resolved in a namespace, and a bag's namespace."""

from __future__ import annotations

import pytest

from cyborg_common.topics import STATE, namespace_of, resolved

SWARM_STATE = "cyborg_msgs/msg/SwarmState"


def test_relative_names_resolve_in_the_namespace_and_absolute_ones_stay():
    assert resolved(STATE) == "/swarm/state"
    assert resolved(STATE, "/exp1") == "/exp1/swarm/state"
    assert resolved(STATE, "/lab/run_2/") == "/lab/run_2/swarm/state"
    assert resolved("/vrpn_mocap/cyborg00/pose", "/exp1") == "/vrpn_mocap/cyborg00/pose"


def test_a_bags_namespace_is_where_its_swarm_state_is():
    assert namespace_of({"/swarm/state": SWARM_STATE, "/clock": "rosgraph_msgs/msg/Clock"}) == "/"
    assert namespace_of({"/exp1/swarm/state": SWARM_STATE, "/exp1/clock": "x"}) == "/exp1"
    assert namespace_of({"/other": "x"}) == "/"  # none: the root, whose state is then missing
    assert namespace_of({"/a/swarm/state": "std_msgs/msg/String"}) == "/"  # not a swarm state
    with pytest.raises(ValueError, match=r"several experiments' /swarm/state \(/a, /b\)"):
        namespace_of({"/a/swarm/state": SWARM_STATE, "/b/swarm/state": SWARM_STATE})
