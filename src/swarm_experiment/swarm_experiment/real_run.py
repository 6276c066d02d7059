"""real_run: the same graph against the lab: mocap from its driver, radio to real backpacks.

    real_run [--mocap-params FILE] [--radio-params FILE] [--algorithm A] [--duration S]
             [--max-bag-duration S] [--radio-timeout S] [--out DIR] [--live [PORT]]

Defaults: config/mocap_vrpn.yaml (vrpn_mocap topics) and config/radio_serial.yaml (a dongle on
/dev/ttyACM0). Refuses to start unless the bridge, with the mocap parameter file as rcl applies
it, accepts the leader's poses at 50 Hz or more (``mocap_check``: right frame, on the field once
placed, not just arriving), the radio's safety limits load and its base station answers within
--radio-timeout s (nothing else is started before; a link lost later is reconnected).
Runs until --duration (wall s) passes or Ctrl-C; then stops the graph and reports the bag.
--max-bag-duration S starts a new bag file every S s (a crash then loses at most the file in
progress). Start the mocap driver yourself; e-stop at any time: ``scripts/ros2_run.sh
cyborg_common estop on`` (or SetBool true on /radio/estop, or from Foxglove with ``--live``). A
node that exits is restarted (at most 3 times), said on stderr.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from cyborg_common.cli import EXIT_FAILED, EXIT_OK, CliError, run_cli
from cyborg_common.config import ConfigError, config_dir
from cyborg_common.mocap_frame import MocapLayout
from cyborg_common.ros2_run import command
from cyborg_common.swarm import swarm_from_values
from swarm_bag.bag import Bag, BagError

from .errors import ERRORS
from .graph import (
    BRIDGE,
    LEADER,
    RADIO,
    NodeSpec,
    add_live_option,
    goal_of,
    live_view_node,
    real_graph,
)
from .processes import (
    RADIO_TIMEOUT,
    GraphError,
    ProcessGraph,
    default_run_dir,
    stop_on_signals,
    wait_for_radio_link,
)
from .provenance import provenance
from .report import run_from_bag, write_report

__all__ = ["leader_mocap_topic", "main"]

MIN_MOCAP_RATE = 50.0  # Hz the leader's mocap topic must reach before anything starts
FEED_TIMEOUT = 10.0  # s to wait for its first pose
FEED_WINDOW = 2.0  # s of its poses judged from the first


def leader_mocap_topic(bridge: NodeSpec) -> str:
    """The topic the bridge will read the leader's poses from, with its parameter files applied:
    its MocapFrame topic, or the leader's PoseStamped topic (as given: relative to the
    bridge's namespace, the root here)."""
    values = bridge.values()
    if MocapLayout(values["input"]) is MocapLayout.FRAME:
        topic = values["frame_topic"]
    else:
        swarm = swarm_from_values(values)
        topic = values["topic_pattern"].format(body=swarm.body_name(swarm.leader_id))
    return topic if topic.startswith("/") else f"/{topic}"


def main(argv: list[str] | None = None) -> int:
    """Run the graph on the lab's feeds; the exit code."""
    ap = argparse.ArgumentParser(prog="real_run", description=__doc__.split("\n\n")[0])
    ap.add_argument("--mocap-params", type=Path, default=config_dir() / "mocap_vrpn.yaml")
    ap.add_argument("--radio-params", type=Path, default=config_dir() / "radio_serial.yaml")
    ap.add_argument("--algorithm", default="tgi")
    ap.add_argument(
        "--duration", type=float, default=0.0, help="wall s to run (default 0: until Ctrl-C)"
    )
    ap.add_argument(
        "--max-bag-duration", type=float, default=0.0, help="s per bag file (default 0: one file)"
    )
    ap.add_argument(
        "--radio-timeout",
        type=float,
        default=RADIO_TIMEOUT,
        help=f"s the base station has to answer the radio (default {RADIO_TIMEOUT:g})",
    )
    ap.add_argument("--out", type=Path)
    add_live_option(ap)
    args = ap.parse_args(argv)
    return run_cli("real_run", lambda: run_in_the_lab(args, argv), ERRORS)


def run_in_the_lab(args: argparse.Namespace, argv: list[str] | None) -> int:
    """The lab run ``args`` describe: pre-flight, the graph until Ctrl-C (or ``--duration``),
    the report; the exit code."""
    out = args.out or default_run_dir(f"real-{args.algorithm}")
    try:
        mocap_params = args.mocap_params.resolve()
        nodes = real_graph(
            args.algorithm,
            out / "bag",
            mocap_params,
            args.radio_params.resolve(),
            args.max_bag_duration,
            provenance(
                ["real_run", *(sys.argv[1:] if argv is None else argv)],
                [args.mocap_params, args.radio_params],
            ),
        )
        if args.live is not None:
            nodes.append(live_view_node(args.live, sim_time=False, params_files=(mocap_params,)))
        by_name = {n.name: n for n in nodes}
        topic = leader_mocap_topic(by_name[BRIDGE])
    except (ConfigError, KeyError, ValueError, OSError) as exc:
        raise CliError(f"cannot read the mocap parameters {args.mocap_params}: {exc}") from exc
    print(
        f"real_run: checking the mocap feed on {topic} as the bridge takes it (up to "
        f"{FEED_TIMEOUT:g} s for the leader's first pose, then {FEED_WINDOW:g} s of them)",
        flush=True,
    )
    check = command(
        "mocap_bridge",
        "mocap_check",
        [
            *("--timeout", f"{FEED_TIMEOUT:g}", "--window", f"{FEED_WINDOW:g}"),
            *("--min-rate", f"{MIN_MOCAP_RATE:g}"),
            *by_name[BRIDGE].argv(),  # the bridge's own parameter files and values
        ],
    )
    if subprocess.run(check).returncode != 0:
        raise CliError(
            "the bridge would not track the leader (see above); start the mocap driver, or fix "
            "the mocap parameters, first"
        )
    stop_on_signals()
    code = EXIT_OK
    try:
        with ProcessGraph(out / "logs") as graph:
            try:
                (radio,) = graph.start_all([by_name[RADIO]])
                wait_for_radio_link(radio, args.radio_timeout)
            except GraphError as exc:
                raise CliError(f"the radio refused to start: {exc}") from exc
            graph.start_all([n for n in nodes if n.name != RADIO])
            print(
                f"real_run: running ({args.algorithm}); Ctrl-C to stop. Logs: {out / 'logs'}",
                flush=True,
            )
            graph.supervise()  # a node that exits is restarted (bounded), said on stderr
            deadline = time.monotonic() + args.duration if args.duration > 0 else float("inf")
            while time.monotonic() < deadline and not graph.supervision_failed:
                time.sleep(0.1)
            if graph.supervision_failed:
                print(f"real_run: {graph.supervision_failed}; stopping the graph", file=sys.stderr)
                code = EXIT_FAILED
    except GraphError as exc:  # the run so far is still reported
        print(f"real_run: {exc}", file=sys.stderr)
        code = EXIT_FAILED
    except KeyboardInterrupt:
        print("real_run: stopped", file=sys.stderr)
    return report(out, args.algorithm, goal_of(by_name[LEADER])) or code


def report(out: Path, algorithm: str, goal: tuple[float, float, float]) -> int:
    """Every run that recorded is reported; the exit code of that."""
    if not (out / "bag" / "metadata.yaml").exists():
        return EXIT_OK
    try:
        write_report(run_from_bag(Bag(out / "bag"), goal, algorithm, None), out / "report")
    except (BagError, ValueError) as exc:
        raise CliError(f"the report failed: {exc}") from exc
    print(f"report: {out / 'report' / 'report.md'}")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
