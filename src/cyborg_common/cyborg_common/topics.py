"""The graph's topic and service names, written once.

They are relative, so a graph started in a namespace (``--ros-args -r __ns:=/exp1``, which
:func:`swarm_experiment.graph.in_namespace` adds with the remap of /clock) has topics of its
own, and two experiments share a ROS domain without seeing each other's. In the root namespace
they resolve to the names the bags and Foxglove layouts use (``/swarm/state``, ...).
"""

from __future__ import annotations

__all__ = [
    "APPLIED",
    "ARENA_EVENTS",
    "ARENA_MARKERS",
    "ARENA_TRUTH",
    "CLOCK",
    "DIAGNOSTICS",
    "ESTOP",
    "GOAL",
    "GOAL_IN_FORCE",
    "IMU",
    "LIVE_METRICS",
    "LIVE_SCENE",
    "ONBOARD_STATE",
    "PLANS",
    "RADIO_STATUS",
    "RECORDER_NODE",
    "REFUSED",
    "STATE",
    "STEP_SPEEDS",
    "STIMULUS",
    "UNACKNOWLEDGED",
    "UWB_RANGES",
    "namespace_of",
    "resolved",
]

STATE = "swarm/state"  # cyborg_msgs/SwarmState: the bridge's estimate of every cyborg
PLANS = "swarm/plans"  # cyborg_msgs/PlanRound: the planners' desired motions, a round a message
GOAL = "swarm/goal"  # geometry_msgs/PointStamped: an operator's goal for the leader (latched)
# geometry_msgs/PointStamped: the goal the leader leads to, at start-up and at each change it
# took, stamped with the time it took effect (latched, with its history)
GOAL_IN_FORCE = "swarm/goal_in_force"
STIMULUS = "swarm/stimulus"  # cyborg_msgs/StimulusRound: the tracker's requests to the radio
LIVE_METRICS = "swarm/live_metrics"  # cyborg_msgs/SwarmMetrics: the live view's running figures
LIVE_SCENE = (
    "swarm/live_scene"  # visualization_msgs/MarkerArray: the live view's 3D scene of the estimates
)
APPLIED = "radio/applied"  # cyborg_msgs/Stimulus: pulses the base station acknowledged
UNACKNOWLEDGED = "radio/unacknowledged"  # cyborg_msgs/Stimulus: sent, never acknowledged
REFUSED = "radio/refused"  # cyborg_msgs/RefusedStimulus: refused before sending, and why
RADIO_STATUS = "radio/status"  # cyborg_msgs/BackpackStatus
ESTOP = "radio/estop"  # std_srvs/SetBool service
ARENA_TRUTH = "arena/truth"  # cyborg_msgs/SwarmState: the simulator's ground truth
ARENA_EVENTS = "arena/events"  # cyborg_msgs/ArenaEvent
ARENA_MARKERS = "arena/markers"  # visualization_msgs/MarkerArray
IMU = "imu/{body}"  # sensor_msgs/Imu per cyborg ({body}: its body name), onboard sensing
STEP_SPEEDS = "imu/step_speeds"  # cyborg_msgs/StepSpeeds: walking speeds from the step frequency
UWB_RANGES = "uwb/ranges"  # cyborg_msgs/UwbRanges: one ranging round of every backpack
ONBOARD_STATE = "onboard/state"  # cyborg_msgs/SwarmState: the onboard localisers' estimates
# diagnostic_msgs/DiagnosticArray: heartbeats and node states; absolute, where diagnostic tools
# listen, whatever the experiment's namespace (status names carry it)
DIAGNOSTICS = "/diagnostics"
# rosgraph_msgs/Clock: simulated time; rclpy's time source takes /clock, so a namespaced graph
# remaps /clock onto its own
CLOCK = "clock"
# the recorder's node name (swarm_bag record): the operator's goal command waits for it, so that
# the goal it sends is in the bag
RECORDER_NODE = "recorder"


def resolved(name: str, namespace: str = "/") -> str:
    """The absolute name of ``name`` in ``namespace`` (an absolute name stays as it is)."""
    if name.startswith("/"):
        return name
    return f"{namespace.rstrip('/')}/{name}"


def namespace_of(topics: dict[str, str]) -> str:
    """The namespace of the experiment whose topics (``{topic: type}``, as a bag lists them) hold
    its :data:`STATE`: '/' for the root namespace, and when none does. ValueError when several
    experiments' do."""
    suffix = "/" + STATE
    found = sorted(
        t[: -len(suffix)] or "/"
        for t, kind in topics.items()
        if t.endswith(suffix) and kind == "cyborg_msgs/msg/SwarmState"
    )
    if len(found) > 1:
        raise ValueError(f"it holds several experiments' {suffix} ({', '.join(found)})")
    return found[0] if found else "/"
