"""The operator's commands through scripts/ros2_run.sh (no ros2cli needed): e-stop set and cleared,
a goal sent (and one published with rclpy's default QoS, as `ros2 topic pub` does), the live
topics listed with their types and rates."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from geometry_msgs.msg import PointStamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from cyborg_common.ros.qos import LATCHED, RELIABLE
from cyborg_msgs.msg import BackpackStatus, PlanRound
from cyborg_test_common import FIXTURES
from cyborg_test_common.graph_harness import ROS2_RUN, wait_until
from cyborg_test_common.rounds import plans_of
from swarm_experiment.graph import LEADER, node

pytestmark = pytest.mark.graph
TALKER = FIXTURES / "talker.py"


def operator(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", str(ROS2_RUN), "cyborg_common", *args], capture_output=True, text=True, timeout=90
    )


def goals_in(bag: Path) -> dict[str, list[tuple[str, float, float]]]:
    """The goals a bag holds, by topic, as Foxglove's reader decodes them."""
    out: dict[str, list[tuple[str, float, float]]] = {"/swarm/goal": [], "/swarm/goal_in_force": []}
    with next(bag.glob("*.mcap")).open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages(topics=list(out)):
            out[channel.topic].append((msg.header.frame_id, msg.point.x, msg.point.y))
    return out


def leader_target(plans) -> tuple[float, float] | None:
    mine = [p for p in plans_of(plans) if p.cyborg_id == 0]
    return mine[-1].target if mine else None


def test_estop_goal_and_topics_from_the_shell(graph, probe, tmp_path):
    status = probe.subscribe("/radio/status", BackpackStatus, RELIABLE)
    plans = probe.subscribe("/swarm/plans", PlanRound, RELIABLE)
    recorder = graph.run("swarm_bag", "record", "-a", "-o", str(tmp_path / "bag"))
    graph.run(
        "backpack_radio", "backpack_radio", "--ros-args", "-p", "transport:=dry_run"
    ).wait_for_output("radio over", 60)
    recorder.wait_for_output("recording", 60)
    leader = graph.run("tgi_planner", "leader_planner")
    leader.wait_for_output("leading to", 60)
    # the swarm state the leader plans on
    graph.run_python(TALKER, "--ros-args", "-p", "rate:=20.0")

    on = operator("estop", "on")
    assert on.returncode == 0 and "e-stop set" in on.stdout, on.stdout + on.stderr
    wait_until(lambda: status and status[-1].estop, 20, "the radio in e-stop")
    off = operator("estop", "off")
    assert off.returncode == 0 and "cleared" in off.stdout
    wait_until(lambda: status and not status[-1].estop, 20, "the e-stop cleared")

    sent = operator("goal", "2.5", "0.5")
    assert sent.returncode == 0 and "in force at the leader" in sent.stdout, sent.stderr
    wait_until(lambda: leader_target(plans) == pytest.approx((2.5, 0.5)), 20, "the new goal")

    # ros2cli's `ros2 topic pub` default: reliable, volatile, keep last 10
    pub = probe.publisher("/swarm/goal", PointStamped, 10)
    wait_until(lambda: pub.get_subscription_count() > 0, 20, "the leader matched a volatile pub")
    goal = PointStamped()
    goal.header.frame_id = "arena"
    goal.point.x, goal.point.y = 1.0, 3.0
    pub.publish(goal)
    wait_until(lambda: leader_target(plans) == pytest.approx((1.0, 3.0)), 20, "the volatile goal")
    # in the mocap's frame: refused (it would be misplaced by the arena's placement)
    goal.header.frame_id = "world"
    goal.point.x = 2.0
    pub.publish(goal)
    leader.wait_for_output("goals are in the arena frame 'arena'", 20)
    goal.header.frame_id = "arena"

    # off the field: the command refuses it, and the leader refuses one published anyway
    off = operator("goal", "2.0", "999")
    assert off.returncode == 2 and "outside the field" in off.stderr, off.stdout + off.stderr
    latched = probe.publisher("/swarm/goal", PointStamped, LATCHED)
    goal.point.x, goal.point.y = -50.0, 2.0
    latched.publish(goal)
    leader.wait_for_output("outside the field", 20)
    assert leader_target(plans) == pytest.approx((1.0, 3.0))

    # the goals are part of the record: the command's (it waited for the recorder) and each the
    # leader took, from its start-up goal on, in the arena frame
    listed = operator("topic_check", "--all", "--window", "1.0")
    assert "/swarm/goal_in_force" in listed.stdout, listed.stdout
    assert recorder.stop() == 0
    recorded = goals_in(tmp_path / "bag")
    assert ("arena", 2.5, 0.5) in recorded["/swarm/goal"], recorded
    start = tuple(node(LEADER).values()["goal.position"])
    assert recorded["/swarm/goal_in_force"] == [
        ("arena", *start),
        ("arena", 2.5, 0.5),
        ("arena", 1.0, 3.0),
    ]

    assert listed.returncode == 0, listed.stderr
    line = next((x for x in listed.stdout.splitlines() if x.split()[0] == "/swarm/state"), None)
    assert line and "cyborg_msgs/msg/SwarmState" in line, listed.stdout
    assert 10.0 <= float(line.split()[-2]) <= 30.0  # the talker's 20 Hz
