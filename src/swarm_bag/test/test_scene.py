"""swarm_bag.scene: the live view's 3D scene of a swarm state (pure, on the real message
classes)."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker, MarkerArray

from cyborg_test_common.swarm_factory import swarm
from swarm_bag.scene import LEADER_RGBA, UNTRACKED_RGBA, SceneFactory


def test_the_field_goal_cyborgs_and_their_targets_are_drawn():
    state = swarm([(0, 1.0, 1.0), (1, 1.2, 1.0), (2, 1.4, 1.0, 0.0, False)])
    scene = SceneFactory(Marker, MarkerArray, Point, "world").scene(
        state, (0.0, 3.5, 0.0, 3.5), (3.0, 1.75, 0.4), {0: (3.0, 1.75), 2: (0.0, 0.0)}
    )
    by_ns: dict[str, list] = {}
    for m in scene.markers:
        by_ns.setdefault(m.ns, []).append(m)
    assert [(p.x, p.y) for p in by_ns["field"][0].points][:3] == [(0, 0), (3.5, 0), (3.5, 3.5)]
    assert by_ns["goal"][0].scale.x == 0.8
    cyborgs = {m.id: m for m in by_ns["cyborgs"]}
    assert sorted(cyborgs) == [0, 1, 2] and cyborgs[1].pose.position.x == 1.2
    colour = lambda m: (m.color.r, m.color.g, m.color.b, m.color.a)  # noqa: E731
    assert colour(cyborgs[0]) == LEADER_RGBA and colour(cyborgs[2]) == UNTRACKED_RGBA
    # a line to the leader's target; none from the untracked cyborg (its pose is stale)
    line = [(p.x, p.y) for p in by_ns["targets"][0].points]
    np.testing.assert_allclose(line, [(1.0, 1.0), (3.0, 1.75)])
