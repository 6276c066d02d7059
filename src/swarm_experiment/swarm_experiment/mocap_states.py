"""The swarm states a bag's recorded mocap gives through the bridge's estimator (no rclpy): what a
run is measured from when its bag holds the mocap driver's topics and ``/radio/applied`` but no
``/swarm/state`` (``ros2 bag record`` of a lab's own topics). The same ``SwarmEstimator`` the
bridge node runs takes each recorded pose at the time the recorder received it, and a state is
taken every :data:`STATE_PERIOD_S`, as the bridge publishes them to the planners.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from cyborg_common.arena_frame import arena_frame_from_values
from cyborg_common.mocap_frame import MocapLayout, pose_of
from cyborg_common.mocap_frame import from_msg as frame_from_msg
from cyborg_common.swarm import swarm_from_values
from cyborg_common.swarm_state import SwarmArrays
from mocap_bridge.estimator import estimator_from_values
from mocap_bridge.pose_rounds import PoseRounds
from swarm_bag.bag import Bag

from .graph import BRIDGE, node

__all__ = [
    "FRAME_TYPE",
    "POSE_TYPE",
    "STATE_PERIOD_S",
    "mocap_pattern",
    "mocap_source",
    "mocap_states",
]

STATE_PERIOD_S = 0.1  # s between states: the control period

POSE_TYPE = "geometry_msgs/msg/PoseStamped"
FRAME_TYPE = "cyborg_msgs/msg/MocapFrame"
BODY = "{body}"


def mocap_pattern(topics: dict[str, str], bodies: Sequence[str]) -> str | None:
    """The bridge's topic pattern that names the bag's pose topics (``{topic: type}``) of the
    swarm's ``bodies``, e.g. '/vrpn_mocap/{body}/pose' or '/vicon/{body}/{body}'; None if the bag
    has none.
    """
    for topic in sorted(t for t, kind in topics.items() if kind == POSE_TYPE):
        parts = topic.split("/")
        if any(body in parts for body in bodies):
            name = next(body for body in bodies if body in parts)
            return "/".join(BODY if part == name else part for part in parts)
    return None


def mocap_source(topics: dict[str, str], bodies: Sequence[str]) -> tuple[dict[str, str], list[str]]:
    """The bridge parameters that read the bag's mocap (``{topic: type}``), and the topics to play:
    its MocapFrame topic if it has one, else its per-body pose topics. ValueError if it has
    neither."""
    frames = sorted(t for t, kind in topics.items() if kind == FRAME_TYPE)
    if frames:
        return {"input": MocapLayout.FRAME.value, "frame_topic": frames[0]}, frames[:1]
    pattern = mocap_pattern(topics, bodies)
    if pattern is None:
        raise ValueError("it holds no mocap frame or pose topics of the swarm's bodies")
    poses = [t for t, kind in topics.items() if kind == POSE_TYPE]
    return {"input": MocapLayout.POSES.value, "topic_pattern": pattern}, poses


def mocap_states(bag: Bag, swarm: Mapping[str, Any] | None = None) -> list[SwarmArrays]:
    """The states the bridge would have published from the bag's mocap (its MocapFrame topic,
    else its bodies' pose topics, whatever driver named them), with the swarm's parameters
    ``swarm`` (the run's, as its bag says) over config/'s; ValueError when the bag holds no
    mocap of the swarm's bodies."""
    values = node(BRIDGE, swarm).values()
    topics = {name: t.msgtype for name, t in bag.topics.items()}
    definition = swarm_from_values(values)
    source, wanted = mocap_source(topics, definition.bodies)
    values = {**values, **source}
    estimator = estimator_from_values(values, definition, arena_frame_from_values(values))
    pattern = values.get("topic_pattern", "")
    head, _, tail = pattern.partition("{body}")
    states: list[SwarmArrays] = []
    rounds = PoseRounds(definition.size)
    due: float | None = None
    received = 0.0  # s, the current record's time

    def state_due() -> None:  # a state every STATE_PERIOD_S, as the bridge's are recorded
        nonlocal due
        if due is not None and received >= due:
            states.append(estimator.snapshot(received))
            due = max(due + STATE_PERIOD_S, received)

    for rec in bag.records(wanted):
        received = rec.timestamp * 1e-9
        msg = bag.deserialize(rec)
        try:
            if rec.msgtype == FRAME_TYPE:
                estimator.add_frame(frame_from_msg(msg), received, msg.header.frame_id)
                state_due()  # a frame message holds its whole frame
            else:
                stamp, position, orientation = pose_of(msg)
                rounds.add_pose(
                    estimator,
                    rec.topic.removeprefix(head).removesuffix(tail),
                    stamp,
                    received,
                    position,
                    orientation,
                    msg.header.frame_id,
                    state_due,
                )
        except ValueError:
            continue  # a malformed frame: refused whole, as the bridge refuses it
        if due is None and estimator.seen_any:
            due = received + STATE_PERIOD_S
    return states
