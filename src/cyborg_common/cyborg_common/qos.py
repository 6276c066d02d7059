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
