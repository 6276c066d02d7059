"""The QoS of each kind of topic in the contract (README, "Topics")."""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

# Mocap poses: what vrpn_mocap and the Vicon drivers publish (best effort, keep last 5).
MOCAP = qos_profile_sensor_data

# State, plans, stimuli, status, events: every message matters to the tracker and to the bag.
RELIABLE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=50,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

# Goal and static markers: a node that starts late still gets the last one.
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# The goals in force, each as it takes effect: latched with its history, so a recorder or a
# report that joins late still gets every goal of the run (up to the depth).
GOAL_HISTORY = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# The goal's subscribers (the leader, the live view) take it both ways: transient local, the
# latched goal of a publisher that came first (the live view, the operator's goal command);
# volatile, ros2cli's default QoS (`ros2 topic pub`), which a transient-local subscription does
# not match. A goal that comes both ways is taken twice.
GOAL_SUBSCRIPTIONS = (LATCHED, RELIABLE)
