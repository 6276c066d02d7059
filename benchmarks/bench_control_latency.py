"""Control latency of the live graph, wall clock: a mocap frame to the radio frame carrying the
stimulus decided on it, each frame traced on its own, with the time of every hop.

The graph is the real one (mocap_bridge, swarm_planners, leader_planner, stim_tracker,
backpack_radio, each a process over Fast DDS on loopback), on wall time. This script is the
world around it: it publishes the mocap at 100 Hz, stamped with the wall time of its frame (with
``--layout frame``, arena_sim's: one MocapFrame per frame; with ``poses``, a vrpn-style driver's:
a PoseStamped per body, all at a frame's instant or, with ``--out-of-phase``, each body at its own
time across the period, as many drivers send them), and it is the radio base station
(arena_sim's, on UDP loopback), stamping each stimulus frame as it arrives. The cyborgs stand on
a grid wider than the free range, each facing away from the crowd, so every one is steered again
and again (TGI's move-toward-crowd).

A stimulus on /swarm/stimulus carries the stamp of the state it was decided on, which carries the
newest mocap frame's stamp; the same stamp on /swarm/state and /swarm/plans gives each hop:
bridge (frame -> state), planner (state -> plan), tracker (plan -> stimulus), radio (stimulus ->
radio frame). The hop times are when this process received each message, which is when the
next node did too, give or take a DDS delivery. From each pose's arrival: the state carries, for
each cyborg, when the bridge received the pose it holds (``last_valid_pose_time``, the bridge's
wall clock), so each radio frame is also traced from its own cyborg's pose; in phase that is the
frame's arrival, out of phase it adds the wait for the period's later bodies.

    python benchmarks/bench_control_latency.py [--sizes 20,100] [--seconds 20] [--layout frame]
        [--out-of-phase]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import threading
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

os.environ.setdefault("ROS_DOMAIN_ID", "158")
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

from geometry_msgs.msg import PoseStamped

from arena_sim.base_station import BaseStation, BaseStationParams, UdpBaseStation
from cyborg_common import mocap_frame
from cyborg_common.mocap_frame import MocapLayout
from cyborg_common.radio_protocol import StimulusCommand
from cyborg_common.ros.qos import MOCAP, RELIABLE
from cyborg_common.stamps import seconds, to_parts
from cyborg_common.swarm_state import from_msg
from cyborg_msgs.msg import MocapFrame, PlanRound, StimulusRound, SwarmState
from cyborg_test_common.graph_harness import Probe, wait_until
from swarm_experiment.graph import BRIDGE, LEADER, PLANNERS, RADIO, TRACKER, node
from swarm_experiment.processes import ProcessGraph
from swarm_experiment.sim_run import free_udp_port

FRAME_PERIOD = 0.01  # s: 100 Hz mocap
SPACING = 0.34  # m between grid neighbours: more than the free range (0.3 m), so all are steered
WARM_UP = 3.0  # s after the first stimulus frame before anything is counted
PAIRING_SLACK = 0.001  # s a stimulus may reach this process after the radio frame it is in
PAIRING_WINDOW = 0.4  # s: a stimulus not in a radio frame by then was not sent (a cyborg's next
# pulse comes 0.8 s after its last, so a frame is never paired with the pulse after its own)


def grid(n: int) -> list[tuple[float, float, float]]:
    """(x m, y m, heading rad) of n cyborgs on a square grid, each facing away from its centre."""
    side = math.ceil(math.sqrt(n))
    cells = [(0.2 + SPACING * (k % side), 0.2 + SPACING * (k // side)) for k in range(n)]
    cx, cy = np.mean(cells, axis=0)
    return [(x, y, math.atan2(y - cy, x - cx) if (x, y) != (cx, cy) else 0.0) for x, y in cells]


class World:
    """The mocap feed (100 Hz, wall-clock stamps) and the base station, each on its own thread."""

    def __init__(self, probe: Probe, n: int, layout: MocapLayout, out_of_phase: bool = False):
        self.poses = grid(n)
        self.layout = layout
        self.spacing = FRAME_PERIOD / n if out_of_phase else 0.0  # s between bodies' sends
        if layout is MocapLayout.FRAME:
            self.frame_pub = probe.publisher("/mocap/frame", MocapFrame, MOCAP)
            self.names = tuple(f"cyborg{k:02d}" for k in range(n))
            self.position = np.array([(x, y, 0.02) for x, y, _ in self.poses])
            self.orientation = np.array(
                [(0.0, 0.0, math.sin(a / 2), math.cos(a / 2)) for _, _, a in self.poses]
            )
        else:
            self.pubs = [
                probe.publisher(f"/mocap/cyborg{k:02d}/pose", PoseStamped, MOCAP) for k in range(n)
            ]
        self.radio_port = free_udp_port()
        self.station = UdpBaseStation(
            "127.0.0.1",
            0,
            BaseStation(n, BaseStationParams(1.0, 4.1, 0.0, 0.0)),
            self.radio_port,
        )
        self.frames = 0
        self.radio: list[tuple[float, int]] = []  # (wall s, cyborg id) of each stimulus command
        self._stop = threading.Event()
        self._threads = [
            threading.Thread(target=f, daemon=True) for f in (self._mocap, self._listen)
        ]
        for t in self._threads:
            t.start()

    def _mocap(self) -> None:
        next_frame = time.time()
        while not self._stop.is_set():
            stamp = time.time()
            self._publish(stamp)
            self.frames += 1
            next_frame += FRAME_PERIOD
            time.sleep(max(0.0, next_frame - time.time()))

    def _publish(self, stamp: float) -> None:
        if self.layout is MocapLayout.FRAME:
            shown = mocap_frame.PoseFrame(
                stamp, self.frames, self.names, self.position, self.orientation
            )
            self.frame_pub.publish(mocap_frame.fill_msg(MocapFrame(), shown, "world"))
        else:
            for k, (pub, (x, y, yaw)) in enumerate(zip(self.pubs, self.poses, strict=True)):
                if self.spacing:
                    time.sleep(max(0.0, stamp + k * self.spacing - time.time()))
                sec, nanosec = to_parts(time.time() if self.spacing else stamp)
                msg = PoseStamped()
                msg.header.frame_id = "world"
                msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
                msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, 0.02
                msg.pose.orientation.z, msg.pose.orientation.w = (
                    math.sin(yaw / 2),
                    math.cos(yaw / 2),
                )
                pub.publish(msg)

    def _listen(self) -> None:
        import select

        while not self._stop.is_set():
            if not select.select([self.station.sock], [], [], 0.05)[0]:
                continue
            now = time.time()
            for command in self.station.poll(now):
                if isinstance(command, StimulusCommand):
                    self.radio.append((now, command.backpack_id))

    def close(self) -> None:
        """Stop both threads and close the station."""
        self._stop.set()
        for t in self._threads:
            t.join(timeout=2)
        self.station.close()


def stamped(probe: Probe, topic: str, msg_type: type) -> list[tuple[float, object]]:
    """(wall s received, message) of every message on ``topic``."""
    out: list[tuple[float, object]] = []
    probe.node.create_subscription(
        msg_type, topic, lambda m: out.append((time.time(), m)), RELIABLE
    )
    return out


def measure(
    n: int, seconds_: float, layout: MocapLayout, log_dir: Path, out_of_phase: bool = False
) -> dict:
    """Latency figures for ``n`` cyborgs over ``seconds_`` s of steady stimulation."""
    probe = Probe("latency_bench")
    states = stamped(probe, "/swarm/state", SwarmState)
    plans = stamped(probe, "/swarm/plans", PlanRound)
    stimuli = stamped(probe, "/swarm/stimulus", StimulusRound)
    world = World(probe, n, layout, out_of_phase)
    size = {"swarm.size": n}
    nodes = [
        node(BRIDGE, {**size, "input": layout.value}),
        node(PLANNERS, size),
        node(LEADER, size),
        node(TRACKER, size),
        node(
            RADIO,
            {
                **size,
                "transport": "udp",
                "udp.remote_port": world.station.port,
                "udp.local_port": world.radio_port,
            },
        ),
    ]
    try:
        with ProcessGraph(log_dir / f"latency_{n}") as graph:
            graph.start_all(nodes, timeout=60)
            wait_until(lambda: world.radio, 60, "the first stimulus frame")
            time.sleep(WARM_UP)
            start, frames0 = time.time(), world.frames
            time.sleep(seconds_)
            end = time.time()
            frame_rate = (world.frames - frames0) / (end - start)
    finally:
        world.close()
        probe.close()
    return trace(n, states, plans, stimuli, world.radio, start, end) | {
        "mocap_frames_per_s": round(frame_rate, 1)
    }


def trace(n, states, plans, stimuli, radio, start: float, end: float) -> dict:
    """Pair each radio command with the stimulus it carries, that with the state it was decided
    on (the newest the tracker had) and with the plan it acted on (the cyborg's newest)."""
    state_at, pose_arrival = {}, {}  # stamp -> when received; (stamp, cyborg) -> its pose's
    for t, m in states:
        stamp = seconds(m.header.stamp)
        if stamp not in state_at:
            state_at[stamp] = t
            s = from_msg(m)
            for cid, arrived in zip(s.id.tolist(), s.last_valid_pose_time.tolist(), strict=True):
                pose_arrival[stamp, cid] = arrived
    plans_of: dict[int, list[tuple[float, float]]] = defaultdict(
        list
    )  # cyborg -> (received, stamp)
    for t, m in plans:  # a planner's round
        for cid in m.cyborg_id:
            plans_of[cid].append((t, seconds(m.header.stamp)))
    pending: dict[int, list[tuple[float, float]]] = defaultdict(list)  # cyborg -> (received, stamp)
    for t, m in stimuli:  # the tracker's round
        for cid in m.cyborg_id:
            pending[cid].append((t, seconds(m.header.stamp)))
    rows, unpaired = [], 0
    for r, cid in sorted(radio):
        queue = pending[cid]
        while queue and queue[0][0] < r - PAIRING_WINDOW:  # never sent (refused, or lost)
            queue.pop(0)
            unpaired += 1
        while len(queue) > 1 and queue[1][0] <= r:  # the newest stimulus sent before this frame
            queue.pop(0)
            unpaired += 1
        if not queue or queue[0][0] > r + PAIRING_SLACK:
            continue  # no stimulus seen before this frame: it cannot be paired
        received, stamp = queue.pop(0)
        acted = [(t, st) for t, st in plans_of[cid] if t <= received + 0.001 and st in state_at]
        if not start <= stamp <= end or stamp not in state_at or not acted:
            continue
        plan_received, plan_stamp = acted[-1]
        s = state_at[stamp]
        rows.append(
            (
                r - pose_arrival[stamp, cid],
                r - stamp,
                s - stamp,
                plan_received - state_at[plan_stamp],
                received - max(plan_received, s),
                r - received,
            )
        )
    a = np.array(rows) * 1000 if rows else np.zeros((0, 6))

    def pct(col: np.ndarray, q: float) -> float:
        return round(float(np.percentile(col, q)), 2) if len(col) else math.nan

    hops = ("bridge", "planner", "tracker", "radio")
    return {
        "cyborgs": n,
        "samples": len(rows),
        "unpaired_stimuli": unpaired,
        # from the newest pose of the state the stimulus was decided on (the frame's arrival)
        "p50_ms": pct(a[:, 1], 50),
        "p95_ms": pct(a[:, 1], 95),
        "p99_ms": pct(a[:, 1], 99),
        # from the arrival of the cyborg's own pose in that state
        "pose_p50_ms": pct(a[:, 0], 50),
        "pose_p99_ms": pct(a[:, 0], 99),
        "hops_p50_ms": {h: pct(a[:, k + 2], 50) for k, h in enumerate(hops)},
        "hops_p99_ms": {h: pct(a[:, k + 2], 99) for k, h in enumerate(hops)},
    }


def main() -> None:
    """Measure each size and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="20,100")
    ap.add_argument("--seconds", type=float, default=20.0, help="s of measuring per size")
    ap.add_argument(
        "--layout",
        choices=[m.value for m in MocapLayout],
        default=MocapLayout.FRAME.value,
        help="the mocap as arena_sim publishes it (frame) or as vrpn_mocap does (poses)",
    )
    ap.add_argument(
        "--out-of-phase",
        action="store_true",
        help="with poses: each body at its own time across the period, not all at once",
    )
    args = ap.parse_args()
    if args.out_of_phase and args.layout != MocapLayout.POSES.value:
        ap.error("--out-of-phase is for --layout poses")
    layout = MocapLayout(args.layout)
    log_dir = Path(os.environ.get("TMPDIR", "/tmp")) / "bench_control_latency"
    results = {}
    for n in map(int, args.sizes.split(",")):
        r = results[str(n)] = measure(n, args.seconds, layout, log_dir, args.out_of_phase)
        print(
            f"{n:>4} cyborgs ({layout.value}): p50 {r['p50_ms']} ms, p95 {r['p95_ms']} ms, "
            f"p99 {r['p99_ms']} ms; from each cyborg's pose p50 {r['pose_p50_ms']} ms, "
            f"p99 {r['pose_p99_ms']} ms "
            f"({r['samples']} frames traced, mocap at {r['mocap_frames_per_s']} Hz); hops p50 "
            + ", ".join(f"{h} {v} ms" for h, v in r["hops_p50_ms"].items()),
            flush=True,
        )
    print(
        json.dumps(
            {
                "control_latency": results,
                "layout": layout.value,
                "out_of_phase": args.out_of_phase,
            }
        )
    )


if __name__ == "__main__":
    main()
