"""swarm_experiment.graph (and the helpers of its executables) without processes: what each node
is started with, and the values it will run with, as rcl would give them."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from rcl_interfaces.srv import GetParameters

from cyborg_common.arena_frame import arena_frame_from_values
from cyborg_common.config import config_dir
from cyborg_test_common.graph_harness import answer
from swarm_experiment.graph import (
    ARENA_SIM,
    BRIDGE,
    KINDS,
    LEADER,
    PLANNERS,
    RADIO,
    RECORDER,
    SimExperiment,
    goal_of,
    in_namespace,
    live_view_node,
    node,
    real_graph,
    recorded_values,
    replan_graph,
    ros_value,
    sim_graph,
    sim_swarm,
)
from swarm_experiment.mocap_states import mocap_pattern, mocap_source
from swarm_experiment.real_run import leader_mocap_topic
from swarm_experiment.replay import param_file_topics


def test_a_graph_in_a_namespace_remaps_its_nodes_and_their_clock():
    (bridge,) = in_namespace([node(BRIDGE, {"publish_rate": 5.0})], "/exp1")
    assert bridge.argv() == [
        "--ros-args",
        "-p",
        "publish_rate:=5.0",
        "-r",
        "__ns:=/exp1",
        "-r",
        "/clock:=/exp1/clock",
    ]
    assert in_namespace([node(BRIDGE)], "/")[0].argv() == []  # the root: nothing added
    for bad in ("exp1", "/exp-1", "/1exp", "/exp1/", "//"):
        with pytest.raises(ValueError, match="a namespace is"):
            in_namespace([bridge], bad)


def test_ros_values_are_what_rcl_parses_back():
    assert ros_value(True) == "true" and ros_value(2) == "2" and ros_value(0.5) == "0.5"
    assert ros_value("1") == '"1"' and ros_value("cyborg{id:02d}") == '"cyborg{id:02d}"'
    assert ros_value([0.0, 3.5]) == "[0.0, 3.5]"
    with pytest.raises(TypeError):
        ros_value({"a": 1})


def test_a_node_argv_puts_arguments_before_ros_args():
    spec = node(RECORDER, {"use_sim_time": True}, ("-a", "-o", "/tmp/b"))
    assert spec.argv() == ["-a", "-o", "/tmp/b", "--ros-args", "-p", "use_sim_time:=true"]
    assert node(BRIDGE).argv() == []
    assert (spec.package, spec.executable, spec.ready) == ("swarm_bag", "record", "recording")


def test_sim_graph_starts_arena_sim_last_and_gives_every_node_the_swarm_size():
    exp = SimExperiment(algorithm="boids", cyborgs=12, seed=4, arena="open_field")
    nodes = sim_graph(exp, bag=None, base_station_port=47001)
    assert [n.name for n in nodes][-1] == ARENA_SIM and RECORDER not in [n.name for n in nodes]
    assert all(n.values()["swarm.size"] == 12 for n in nodes)
    by = {n.name: n for n in nodes}
    assert by[PLANNERS].values()["algorithm"] == "boids"
    assert (
        by[RADIO].values()["udp.remote_port"]
        == by[ARENA_SIM].values()["base_station.port"]
        == 47001
    )
    arena = exp.loaded_arena
    assert by[BRIDGE].values()["arena_frame.bounds"] == [0.0, arena.width, 0.0, arena.height]
    assert goal_of(by[LEADER]) == exp.goal == (*arena.goal_center, arena.goal_radius)
    assert sim_graph(exp, bag=Path("/tmp/b"))[0].name == RECORDER


def test_an_unknown_arena_or_algorithm_is_refused_with_the_choices():
    with pytest.raises(ValueError, match="paper"):
        SimExperiment(arena="no_such_field")
    with pytest.raises(ValueError, match="tgi, tgi_relay, tgi_gather, boids, individual"):
        SimExperiment(algorithm="magic")


@pytest.mark.parametrize("section", ["mocap_bridge", "/mocap_bridge", "/**"])
def test_a_params_file_applies_as_rcl_applies_it(tmp_path, section):
    mocap = tmp_path / "mocap.yaml"
    mocap.write_text(
        f"{section}:\n  ros__parameters:\n    input: poses\n"
        '    topic_pattern: "/lab/{body}/pose"\n'
    )
    nodes = real_graph("tgi", tmp_path / "bag", mocap, tmp_path / "radio.yaml")
    bridge = next(n for n in nodes if n.name == BRIDGE)
    assert leader_mocap_topic(bridge) == "/lab/cyborg00/pose"
    optitrack = config_dir() / "mocap_optitrack.yaml"  # MocapFrame input, the bridge's default
    frames = real_graph("tgi", tmp_path / "bag", optitrack, tmp_path / "radio.yaml")
    assert leader_mocap_topic(next(n for n in frames if n.name == BRIDGE)) == "/mocap/frame"
    assert (
        next(n.name for n in nodes) == RADIO
    )  # its limits load before anything can ask for a pulse


def test_a_node_section_beats_parameters_which_beat_the_wildcard_as_in_rclpy(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(
        "/**:\n  ros__parameters:\n    publish_rate: 5.0\n    tracking_timeout: 0.3\n"
        "mocap_bridge:\n  ros__parameters:\n    publish_rate: 7.0\n"
    )
    assert node(BRIDGE, params_files=(f,)).values()["publish_rate"] == 7.0
    given = node(BRIDGE, {"publish_rate": 9.0, "tracking_timeout": 0.4}, params_files=(f,))
    assert given.values()["publish_rate"] == 7.0  # rclpy: a node's own section wins
    assert given.values()["tracking_timeout"] == 0.4


@pytest.mark.graph
def test_a_node_runs_with_the_values_the_graph_says(graph, probe, tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(
        "/**:\n  ros__parameters:\n    publish_rate: 5.0\n    tracking_timeout: 0.3\n"
        "    max_speed: 0.6\nmocap_bridge:\n  ros__parameters:\n    publish_rate: 7.0\n"
    )
    spec = node(BRIDGE, {"publish_rate": 9.0, "tracking_timeout": 0.4}, params_files=(f,))
    graph.run(spec.package, spec.executable, *spec.argv()).wait_for_output("bridging", 60)
    client = probe.node.create_client(GetParameters, "/mocap_bridge/get_parameters")
    assert client.wait_for_service(timeout_sec=30), "the bridge's parameter service"
    names = ["publish_rate", "tracking_timeout", "max_speed"]
    got = answer(lambda: client.call_async(GetParameters.Request(names=names)), "its parameters")
    running = [value.double_value for value in got.values]
    assert running == [spec.values()[name] for name in names] == [7.0, 0.4, 0.6]


def test_replan_reads_the_bags_own_mocap_topics():
    bodies = ["cyborg00", "cyborg01"]
    pose = "geometry_msgs/msg/PoseStamped"
    assert (
        mocap_pattern({"/vrpn_mocap/cyborg01/pose": pose, "/clock": "x"}, bodies)
        == "/vrpn_mocap/{body}/pose"
    )
    assert mocap_pattern({"/vicon/cyborg00/cyborg00": pose}, bodies) == "/vicon/{body}/{body}"
    assert mocap_pattern({"/other/thing": pose}, bodies) is None
    vrpn = {"/vrpn_mocap/cyborg00/pose": pose, "/vrpn_mocap/cyborg01/pose": pose}
    mocap, played = mocap_source(vrpn, bodies)
    assert mocap == {"input": "poses", "topic_pattern": "/vrpn_mocap/{body}/pose"}
    assert sorted(played) == sorted(vrpn)
    ours = {"/mocap/frame": "cyborg_msgs/msg/MocapFrame", "/clock": "x", **vrpn}
    assert mocap_source(ours, bodies) == (
        {"input": "frame", "frame_topic": "/mocap/frame"},
        ["/mocap/frame"],
    )
    with pytest.raises(ValueError, match="no mocap frame or pose topics"):
        mocap_source({"/other/thing": pose}, bodies)
    nodes = replan_graph("tgi", Path("/tmp/b"), mocap)
    bridge = next(n for n in nodes if n.name == BRIDGE).values()
    assert bridge["topic_pattern"] == "/vrpn_mocap/{body}/pose" and bridge["input"] == "poses"
    assert next(n for n in nodes if n.name == RADIO).values()["transport"] == "dry_run"


def custom_data(nodes) -> dict[str, str]:
    """The recorder's --custom-data KEY=VALUE values, as its bag keeps them."""
    argv = next(n for n in nodes if n.name == RECORDER).arguments
    pairs = argv[argv.index("--custom-data") + 1 :]
    return dict(a.split("=", 1) for a in pairs if "=" in a and not a.startswith("-"))


def test_a_run_records_its_swarm_and_goal_and_its_replan_takes_them(tmp_path):
    exp = SimExperiment(arena="random:4", cyborgs=5)
    assert exp.goal[:2] != goal_of(node(LEADER))[:2]  # not the paper arena's
    swarm, goal = recorded_values(custom_data(sim_graph(exp, tmp_path / "bag")))
    field = list(exp.loaded_arena.bounds)
    assert swarm == {
        "swarm.size": 5,
        "arena_frame.bounds": field,
        "arena_frame.origin": [0.0, 0.0, 0.0],
        "arena_frame.yaw": 0.0,
        "arena_frame.up": "z",
        "arena_frame.name": "arena",
    }
    assert goal == {"goal.position": list(exp.goal[:2]), "goal.radius": 0.4}
    nodes = replan_graph("tgi", tmp_path / "replan", {}, (), swarm, goal)
    assert all(n.values()["swarm.size"] == 5 for n in nodes if n.name != RECORDER)
    assert goal_of(next(n for n in nodes if n.name == LEADER)) == exp.goal
    assert next(n for n in nodes if n.name == PLANNERS).values()["goal.radius"] == exp.goal[2]
    mocap, radio = tmp_path / "mocap.yaml", tmp_path / "radio.yaml"
    # a lab's placement (OptiTrack, Y up, the field turned and offset) goes into its bag
    mocap.write_text(
        "/**:\n  ros__parameters:\n    swarm:\n      size: 7\n    arena_frame:\n"
        '      origin: [2.0, 0.0, -1.5]\n      yaw: 1.5707963267948966\n      up: "y"\n'
        "      name: lab_field\n"
    )
    lab_swarm, lab_goal = recorded_values(
        custom_data(real_graph("tgi", tmp_path / "b2", mocap, radio))
    )
    assert lab_swarm["swarm.size"] == 7 and lab_swarm["arena_frame.up"] == "y"
    assert lab_swarm["arena_frame.origin"] == [2.0, 0.0, -1.5]
    assert lab_swarm["arena_frame.yaw"] == pytest.approx(math.pi / 2)
    # and its replan places the recorded mocap as the run did
    replanned = replan_graph("tgi", tmp_path / "r2", {}, (), lab_swarm, lab_goal)
    bridge = next(n for n in replanned if n.name == BRIDGE).values()
    placed = arena_frame_from_values(bridge)
    assert (placed.origin, placed.up, placed.name) == ((2.0, 0.0, -1.5), "y", "lab_field")
    assert lab_goal["goal.position"] == list(goal_of(node(LEADER))[:2])
    assert recorded_values({"algorithm": "tgi"}) == ({}, {})  # a bag that does not say
    with pytest.raises(ValueError, match="cannot be read"):
        recorded_values({"goal": "3 1.75"})
    with pytest.raises(ValueError, match="cannot be read"):
        recorded_values({"arena_frame": "0 3.5 0 3.5 0 0 0 0 x"})  # no such up axis
    with pytest.raises(ValueError, match="cannot be read"):
        recorded_values({"arena_frame": "0 3.5 0 3.5 0 0 0 0 z /arena"})  # no tf2 frame name
    # a bag from before frames were named: its placement, and the reader's own name kept
    older, _ = recorded_values({"arena_frame": "0 3.5 0 3.5 1 0 0 0 z"})
    assert older["arena_frame.origin"] == [1.0, 0.0, 0.0] and "arena_frame.name" not in older


def _swarm_and_frame(spec) -> tuple[int, object]:
    values = spec.values()
    return values["swarm.size"], arena_frame_from_values(values)


def test_every_node_of_a_real_run_takes_the_labs_swarm_and_arena_frame(tmp_path):
    mocap = tmp_path / "mocap.yaml"
    mocap.write_text(
        "/**:\n  ros__parameters:\n    swarm:\n      size: 12\n    arena_frame:\n"
        '      bounds: [-2.0, 2.0, -1.0, 3.0]\n      origin: [1.0, 2.0, 0.0]\n      up: "y"\n'
        "mocap_bridge:\n  ros__parameters:\n    input: poses\n"
    )
    radio = tmp_path / "radio.yaml"
    radio.write_text("backpack_radio:\n  ros__parameters:\n    transport: serial\n")
    nodes = real_graph("tgi", tmp_path / "bag", mocap, radio)
    nodes.append(live_view_node(8765, sim_time=False, params_files=(mocap,)))
    seen = {n.name: _swarm_and_frame(n) for n in nodes if n.name != RECORDER}
    (size, frame), *_ = set(seen.values())
    assert len(set(seen.values())) == 1, seen  # the leader refuses goals off the lab's field
    assert size == 12 and frame.bounds == (-2.0, 2.0, -1.0, 3.0) and frame.up == "y"


def test_every_node_of_a_simulated_run_takes_its_arenas_field_unplaced():
    exp = SimExperiment(arena="random:3", cyborgs=6)
    nodes = [*sim_graph(exp), live_view_node(8765, sim_time=True, swarm=sim_swarm(exp))]
    frames = {_swarm_and_frame(n) for n in nodes}
    ((size, frame),) = frames
    assert size == 6 and frame.bounds == exp.loaded_arena.bounds and frame.identity


def test_replan_with_a_mocap_parameter_file_plays_the_topics_it_reads(tmp_path):
    pose = "geometry_msgs/msg/PoseStamped"
    f = tmp_path / "mocap.yaml"
    f.write_text(
        "mocap_bridge:\n  ros__parameters:\n    input: poses\n"
        '    topic_pattern: "/lab/{body}/pose"\n'
    )
    topics = {"/lab/cyborg00/pose": pose, "/lab/cyborg03/pose": pose, "/clock": "x"}
    assert param_file_topics(topics, f) == ["/lab/cyborg00/pose", "/lab/cyborg03/pose"]
    # the run's swarm over the file's: the bodies the replanning bridge then reads
    assert param_file_topics(topics, f, {"swarm.size": 2}) == ["/lab/cyborg00/pose"]
    with pytest.raises(ValueError, match=r"read /lab/cyborg00/pose .* are /vrpn_mocap/cyborg00"):
        param_file_topics({"/vrpn_mocap/cyborg00/pose": pose}, f)
    bridge = next(n for n in replan_graph("tgi", tmp_path / "b", {}, (f,)) if n.name == BRIDGE)
    assert bridge.values()["topic_pattern"] == "/lab/{body}/pose"
    assert bridge.values()["use_sim_time"] is True


def test_every_kind_of_node_is_an_installed_executable():
    from cyborg_common.ros2_run import executable_path

    for kind in KINDS.values():
        assert executable_path(kind.package, kind.executable).is_file()
