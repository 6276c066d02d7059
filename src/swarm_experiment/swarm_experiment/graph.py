"""The swarm graph, described once: which nodes, their parameters, the order they start in.

A :class:`NodeSpec` names a node's package and executable, the parameters it is given on top
of its defaults in ``config/`` (and of any parameter files), and the log line that says it is
up. The graphs below are lists of them in start order. Two transports run the same list:
:mod:`swarm_experiment.processes` starts each as a process through ``ros2 run`` (real DDS), and
:mod:`swarm_experiment.headless` builds the same cores from the same values in one process
(:meth:`NodeSpec.values` is what the node itself will run with).
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

from arena_sim.arena import Arena, arena_file, load_arena
from arena_sim.generate import is_generated
from arena_sim.world import DEFAULTS as ARENA_DEFAULTS
from backpack_radio.driver import DEFAULTS as RADIO_DEFAULTS
from cyborg_common.arena_frame import ArenaFrame, arena_frame_from_values
from cyborg_common.config import LEADER_DEFAULTS, Defaults, params_file_values
from cyborg_common.swarm import DEFAULTS as SWARM_DEFAULTS
from cyborg_common.topics import (
    APPLIED,
    CLOCK,
    ONBOARD_STATE,
    PLANS,
    RECORDER_NODE,
    STATE,
    STIMULUS,
    resolved,
)
from mocap_bridge.estimator import DEFAULTS as BRIDGE_DEFAULTS
from onboard_localiser.localiser import DEFAULTS as LOCALISER_DEFAULTS
from stim_tracker.tracker import DEFAULTS as TRACKER_DEFAULTS
from swarm_bag.live_metrics import LIVE_VIEW_DEFAULTS
from tgi_planner.factory import ALGORITHMS, HOST_DEFAULTS

__all__ = [
    "ARENA_SIM",
    "BRIDGE",
    "KINDS",
    "LEADER",
    "LIVE_VIEW",
    "LOCALISER",
    "MOCAP_PARAMETERS",
    "PLANNERS",
    "RADIO",
    "RECORDER",
    "SENSING",
    "TRACKER",
    "NodeKind",
    "NodeSpec",
    "SimExperiment",
    "add_live_option",
    "goal_of",
    "in_namespace",
    "live_view_node",
    "namespace_args",
    "node",
    "real_graph",
    "recorded_values",
    "replan_graph",
    "ros_value",
    "sim_graph",
    "sim_swarm",
]

# node names: each is the node's own name, the label of its process and the stem of its log
RECORDER, BRIDGE, PLANNERS, LEADER, TRACKER, RADIO, ARENA_SIM, LIVE_VIEW, LOCALISER = (
    RECORDER_NODE,
    "mocap_bridge",
    "swarm_planners",
    "leader_planner",
    "stim_tracker",
    "backpack_radio",
    "arena_sim",
    "live_view",
    "onboard_localiser",
)
SENSING = ("mocap", "onboard")  # what the planners and the tracker take the swarm state from
NAMESPACE = re.compile(r"/|(/[A-Za-z][A-Za-z0-9_]*)+")  # a ROS namespace, absolute
MOCAP_PARAMETERS = "mocap_parameters"  # custom_data key: a real run's mocap parameter file, as text
CYBORGS, GOAL_REGION = "cyborgs", "goal"  # custom_data keys: the swarm's size; "X Y R" in m
ARENA_FRAME = "arena_frame"  # custom_data key: "X0 X1 Y0 Y1 OX OY OZ YAW UP" (m, rad)
REPLANNED_TOPICS = (STATE, PLANS, STIMULUS, APPLIED)  # what a replan records


@dataclass(frozen=True)
class NodeKind:
    """What a node of the graph is, whichever graph it is in."""

    package: str
    executable: str
    defaults: Defaults | None  # its section of config/ (None: not a core's node)
    ready: str  # what its log says once it serves
    # restarted by the supervisor when it exits: not the recorder (it refuses to overwrite its bag,
    # whose files stay readable) nor the simulated world (a new one would start again at t = 0)
    restartable: bool = True


KINDS = {
    RECORDER: NodeKind("swarm_bag", "record", None, "recording", restartable=False),
    BRIDGE: NodeKind("mocap_bridge", "mocap_bridge", BRIDGE_DEFAULTS, "bridging"),
    PLANNERS: NodeKind("tgi_planner", "swarm_planners", HOST_DEFAULTS, "planning"),
    LEADER: NodeKind("tgi_planner", "leader_planner", LEADER_DEFAULTS, "leading to"),
    TRACKER: NodeKind("stim_tracker", "stim_tracker", TRACKER_DEFAULTS, "tracking"),
    RADIO: NodeKind("backpack_radio", "backpack_radio", RADIO_DEFAULTS, "radio over"),
    ARENA_SIM: NodeKind("arena_sim", "arena_sim", ARENA_DEFAULTS, "world started", False),
    LIVE_VIEW: NodeKind("swarm_bag", "live_view", LIVE_VIEW_DEFAULTS, "serving the graph"),
    LOCALISER: NodeKind("onboard_localiser", "onboard_localiser", LOCALISER_DEFAULTS, "localising"),
}


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph (see the module docstring)."""

    name: str
    package: str
    executable: str
    parameters: Mapping[str, Any] = field(
        default_factory=dict
    )  # -p name:=value, over the files' /** sections (not over their node sections: values())
    arguments: tuple[str, ...] = ()  # before --ros-args (e.g. the recorder's topics)
    params_files: tuple[Path, ...] = ()  # --params-file, over the config/ defaults
    defaults: Defaults | None = None  # its section of config/ (None: not a core's node)
    ready: str = ""  # what its log says once it serves
    restartable: bool = True  # the supervisor restarts it when it exits (NodeKind.restartable)
    namespace: str = "/"  # the experiment's ROS namespace (see in_namespace)
    remaps: tuple[tuple[str, str], ...] = ()  # (from, to) topic names, relative or absolute

    def argv(self) -> list[str]:
        """The executable's arguments: ``arguments``, then ``--ros-args`` with files, parameters
        and the namespace's remaps."""
        ros = [a for f in self.params_files for a in ("--params-file", str(f))]
        ros += [a for k, v in self.parameters.items() for a in ("-p", f"{k}:={ros_value(v)}")]
        ros += [a for old, new in self.remaps for a in ("-r", f"{old}:={new}")]
        ros += namespace_args(self.namespace)
        return [*self.arguments, *(["--ros-args", *ros] if ros else [])]

    def values(self) -> dict[str, Any]:
        """The parameter values the node runs with, as rclpy gives them: the swarm's and its own
        defaults, then its parameter files' ``/**`` sections, then ``parameters`` (rcl's
        ``-p``, a wildcard too, after the files in :meth:`argv`), then the files' sections
        named for the node, which beat every wildcard.
        """
        values = {**SWARM_DEFAULTS.load(), **(self.defaults.load() if self.defaults else {})}
        for path in self.params_files:
            values.update(params_file_values(path, self.name, named=False))
        values.update(self.parameters)
        for path in self.params_files:
            values.update(params_file_values(path, self.name, wildcard=False))
        return values


def namespace_args(namespace: str) -> list[str]:
    """The remaps that put a node in ``namespace`` (none for the root): its topics there, and
    /clock (which rclpy's time source takes by that absolute name) onto the namespace's clock."""
    if namespace == "/":
        return []
    return ["-r", f"__ns:={namespace}", "-r", f"/clock:={resolved(CLOCK, namespace)}"]


def in_namespace(nodes: list[NodeSpec], namespace: str) -> list[NodeSpec]:
    """The graph ``nodes`` run in ``namespace`` (e.g. '/exp1'), so a second experiment shares
    the ROS domain without seeing this one's topics. ValueError for a name ROS does not take."""
    if not NAMESPACE.fullmatch(namespace):
        raise ValueError(
            f"a namespace is '/' or like /exp1 or /lab/run_2 (letters, digits, _), not "
            f"{namespace!r}"
        )
    return [replace(n, namespace=namespace) for n in nodes]


def ros_value(value: Any) -> str:
    """A value as ``-p name:=VALUE`` wants it (YAML: strings quoted, so '1' stays a string)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(ros_value(v) for v in value) + "]"
    raise TypeError(f"no ROS parameter form for {value!r}")


@dataclass(frozen=True)
class SimExperiment:
    """One simulated trial."""

    algorithm: str = "tgi"
    cyborgs: int = 20
    seed: int = 1
    arena: str = "paper"  # a name in config/arenas/, a YAML path or random:SEED
    real_time_factor: float = 1.0
    duration: float = 300.0  # s of simulated time at most
    sensing: str = "mocap"  # one of SENSING: central mocap, or each cyborg's IMU + UWB

    def __post_init__(self) -> None:
        if self.algorithm not in ALGORITHMS:
            raise ValueError(
                f"algorithm must be one of {', '.join(ALGORITHMS)}, got {self.algorithm!r}"
            )
        if self.sensing not in SENSING:
            raise ValueError(f"sensing must be one of {', '.join(SENSING)}, got {self.sensing!r}")
        if self.cyborgs < 2 or self.duration <= 0 or self.real_time_factor <= 0:
            raise ValueError(
                "an experiment needs at least 2 cyborgs, a duration > 0 and a real-time factor > 0"
            )
        _ = self.loaded_arena  # a ValueError naming the known arenas if there is no such arena

    @property
    def arena_spec(self) -> str:
        """The arena as arena_sim is given it: a generated field's name, or the YAML file's
        path."""
        return self.arena if is_generated(self.arena) else str(arena_file(self.arena).resolve())

    @cached_property
    def loaded_arena(self) -> Arena:
        """The arena, loaded once (its distance fields take a moment to build)."""
        return load_arena(self.arena)

    @property
    def goal(self) -> tuple[float, float, float]:
        """m: the arena's goal region (x, y, radius)."""
        a = self.loaded_arena
        return (float(a.goal_center[0]), float(a.goal_center[1]), float(a.goal_radius))


def node(
    name: str,
    parameters: Mapping[str, Any] | None = None,
    arguments: tuple[str, ...] = (),
    params_files: tuple[Path, ...] = (),
    remaps: tuple[tuple[str, str], ...] = (),
) -> NodeSpec:
    """The node ``name`` (one of :data:`KINDS`) with these parameters, arguments, files and
    topic remaps."""
    kind = KINDS[name]
    return NodeSpec(
        name,
        kind.package,
        kind.executable,
        dict(parameters or {}),
        arguments,
        params_files,
        kind.defaults,
        kind.ready,
        kind.restartable,
        remaps=remaps,
    )


def goal_of(leader: NodeSpec) -> tuple[float, float, float]:
    """m: the goal region (x, y, radius) the leader planner runs with."""
    values = leader.values()
    return (
        float(values["goal.position"][0]),
        float(values["goal.position"][1]),
        float(values["goal.radius"]),
    )


def swarm_run_data(
    cyborgs: int, goal: tuple[float, float, float], arena: ArenaFrame
) -> dict[str, str]:
    """What a bag says of its run's swarm, goal region and arena frame (custom_data), for report
    and replan: a replan places the recorded mocap as the run did."""
    numbers = (*arena.bounds, *arena.origin, arena.yaw)
    return {
        CYBORGS: str(cyborgs),
        GOAL_REGION: " ".join(repr(float(v)) for v in goal),
        ARENA_FRAME: " ".join([*(repr(float(v)) for v in numbers), arena.up, arena.name]),
    }


def recorded_arena_frame(text: str) -> dict[str, Any]:
    """The ``arena_frame.*`` values of a bag's :data:`ARENA_FRAME` (its name only where the bag
    says it: older bags end with the up axis); ValueError if they are no arena frame."""
    words = text.split()
    if len(words) not in (9, 10):
        raise ValueError(f"8 numbers, an axis and a frame name, got {text!r}")
    v = [float(w) for w in words[:8]]
    values: dict[str, Any] = {
        "arena_frame.bounds": v[0:4],
        "arena_frame.origin": v[4:7],
        "arena_frame.yaw": v[7],
        "arena_frame.up": words[8],
    }
    named = {"arena_frame.name": words[9]} if len(words) == 10 else {}
    arena_frame_from_values({"arena_frame.name": "unnamed", **values, **named})  # checks them
    return {**values, **named}


def recorded_values(custom_data: Mapping[str, str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """The parameters a bag's run had (its :func:`swarm_run_data`), for the nodes that replan or
    report it: those of its swarm (its size and arena frame, for every node) and of its goal
    region (for the planners); none that it does not say. ValueError when what it says is not a
    size, a region and a frame."""
    swarm: dict[str, Any] = {}
    goal: dict[str, Any] = {}
    try:
        if CYBORGS in custom_data:
            swarm["swarm.size"] = int(custom_data[CYBORGS])
        if GOAL_REGION in custom_data:
            x, y, radius = (float(v) for v in custom_data[GOAL_REGION].split())
            goal = {"goal.position": [x, y], "goal.radius": radius}
        if ARENA_FRAME in custom_data:
            swarm.update(recorded_arena_frame(custom_data[ARENA_FRAME]))
    except ValueError as err:
        raise ValueError(
            f"its run's cyborgs, goal or arena frame cannot be read: {dict(custom_data)}"
        ) from err
    return swarm, goal


def custom_data_args(values: Mapping[str, Any]) -> tuple[str, ...]:
    """The recorder's ``--custom-data KEY=VALUE ...`` arguments (none for no values)."""
    return ("--custom-data", *(f"{k}={v}" for k, v in values.items())) if values else ()


def sim_swarm(exp: SimExperiment) -> dict[str, Any]:
    """The swarm parameters of a simulated experiment, for every node: its size, and its arena's
    field as the arena frame (arena_sim publishes in the arena frame: nothing to place)."""
    return {
        "swarm.size": exp.cyborgs,
        "arena_frame.bounds": list(exp.loaded_arena.bounds),
        "arena_frame.origin": [0.0, 0.0, 0.0],
        "arena_frame.yaw": 0.0,
        "arena_frame.up": "z",
    }


def sim_graph(
    exp: SimExperiment,
    bag: Path | None = None,
    base_station_port: int = 0,
    radio_port: int = 0,
    custom_data: Mapping[str, str] | None = None,
) -> list[NodeSpec]:
    """The simulated experiment: recorder (when ``bag`` is given), bridge, planners, tracker, radio
    on the simulated base station and, last, arena_sim, which holds the world at t = 0 until the
    bridge (and the recorder) take its mocap. The base station listens on ``base_station_port``
    and answers the radio's ``radio_port`` only (both UDP on loopback; unused headless). The bag
    says what run it is: the experiment's algorithm, seed, arena, cyborgs, duration, real-time
    factor and sensing, and ``custom_data`` (the commit, the command line). With onboard sensing
    arena_sim emulates every backpack's IMU and UWB, the onboard localiser fuses them, and the
    planners and the tracker take its state (a remap of /swarm/state onto onboard/state); the
    bridge still publishes the mocap state, the ground truth the metrics are computed from."""
    gx, gy, radius = exp.goal
    swarm = sim_swarm(exp)
    sim = {"use_sim_time": True, **swarm}
    goal = {"goal.position": [gx, gy], "goal.radius": radius}
    world = {
        **swarm,
        "arena": exp.arena_spec,
        "seed": exp.seed,
        "real_time_factor": exp.real_time_factor,
        "base_station.port": base_station_port,
        "base_station.driver_port": radio_port,
        "start.mocap_subscribers": 2 if bag else 1,
        "sensors.enabled": exp.sensing == "onboard",
    }
    run = {
        "algorithm": exp.algorithm,
        "seed": exp.seed,
        "arena": exp.arena,
        **swarm_run_data(
            exp.cyborgs, exp.goal, arena_frame_from_values(node(BRIDGE, swarm).values())
        ),
        "duration_s": exp.duration,
        "real_time_factor": exp.real_time_factor,
        "sensing": exp.sensing,
        **(custom_data or {}),
    }
    recorder = (
        [node(RECORDER, {"use_sim_time": True}, ("-a", "-o", str(bag), *custom_data_args(run)))]
        if bag
        else []
    )
    onboard = exp.sensing == "onboard"
    sensed = ((STATE, ONBOARD_STATE),) if onboard else ()  # where the control chain looks
    return [
        *recorder,
        node(BRIDGE, sim),
        *([node(LOCALISER, sim)] if onboard else []),
        node(PLANNERS, {**sim, "algorithm": exp.algorithm, **goal}, remaps=sensed),
        node(LEADER, {**sim, **goal}, remaps=sensed),
        node(TRACKER, sim, remaps=sensed),
        node(
            RADIO,
            {
                **sim,
                "transport": "udp",
                "udp.remote_port": base_station_port,
                "udp.local_port": radio_port,
            },
        ),
        node(ARENA_SIM, world),
    ]


def add_live_option(parser) -> None:
    """The runs' ``--live [PORT]`` option (an argparse parser's): serve the run to Foxglove, on
    config/live_view.yaml's port unless given."""
    port = LIVE_VIEW_DEFAULTS.load()["port"]
    parser.add_argument(
        "--live",
        nargs="?",
        type=int,
        const=port,
        metavar="PORT",
        help=f"serve the run to Foxglove on ws://localhost:PORT (default {port})",
    )


def live_view_node(
    port: int,
    sim_time: bool,
    swarm: Mapping[str, Any] | None = None,
    params_files: tuple[Path, ...] = (),
) -> NodeSpec:
    """The live view on ``port`` (Foxglove WebSocket), on the simulated clock or the wall clock,
    with the run's ``swarm`` parameters (:func:`sim_swarm`) or its lab's ``params_files``."""
    parameters = {"port": port, "use_sim_time": sim_time, **(swarm or {})}
    return node(LIVE_VIEW, parameters, params_files=params_files)


def real_graph(
    algorithm: str,
    bag: Path,
    mocap_params: Path,
    radio_params: Path,
    max_bag_duration: float = 0.0,
    custom_data: Mapping[str, str] | None = None,
) -> list[NodeSpec]:
    """The same graph against the lab: the radio first (its safety limits must load before anything
    can ask for a pulse), the recorder, then the bridge on the mocap driver's topics and the rest.
    The mocap parameter file reaches every node (its ``/**`` section, the swarm and its arena
    frame, is read alike by all; its ``mocap_bridge`` section by the bridge). The bag says what
    run it is: the algorithm, the text of the mocap parameter file (so the run replans with it on
    any machine), and ``custom_data``.
    """
    lab = (mocap_params,)
    bridge, leader = node(BRIDGE, params_files=lab), node(LEADER, params_files=lab)
    run = {
        "algorithm": algorithm,
        **swarm_run_data(
            bridge.values()["swarm.size"], goal_of(leader), arena_frame_from_values(bridge.values())
        ),
        MOCAP_PARAMETERS: mocap_params.read_text(),
        **(custom_data or {}),
    }
    split = ("--max-bag-duration", f"{max_bag_duration:g}", *custom_data_args(run))
    return [
        node(RADIO, params_files=(*lab, radio_params)),
        node(RECORDER, arguments=("-a", "-o", str(bag), *split)),
        bridge,
        node(TRACKER, params_files=lab),
        leader,
        node(PLANNERS, {"algorithm": algorithm}, params_files=lab),
    ]


def replan_graph(
    algorithm: str,
    bag: Path,
    mocap: Mapping[str, str],
    mocap_params: tuple[Path, ...] = (),
    swarm: Mapping[str, Any] | None = None,
    goal: Mapping[str, Any] | None = None,
) -> list[NodeSpec]:
    """Fresh bridge, planners and tracker on a recorded run's mocap (``mocap``: the bridge's
    parameters that read it, over its parameter files ``mocap_params``), with the run's ``swarm``
    and ``goal`` parameters (:func:`recorded_values`), the radio in dry run, and a recorder of
    their new decisions.
    """
    sim = {"use_sim_time": True, **(swarm or {})}
    goal = goal or {}
    return [
        node(RECORDER, sim, (*REPLANNED_TOPICS, "-o", str(bag))),
        node(BRIDGE, {**sim, **mocap}, params_files=mocap_params),
        node(PLANNERS, {**sim, "algorithm": algorithm, **goal}),
        node(LEADER, {**sim, **goal}),
        node(TRACKER, sim),
        node(RADIO, {**sim, "transport": "dry_run"}),
    ]
