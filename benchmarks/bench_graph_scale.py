"""The live simulated graph at several swarm sizes: cores per node, memory, real-time factor, and
the share of the mocap the bridge took and the recorder kept.

Each size runs the graph of ``scripts/sim_run.sh`` (:func:`swarm_experiment.graph.sim_graph`:
recorder, bridge, planners, leader, tracker, radio, arena_sim; TGI on the paper arena, seed 1,
asked for real time; above 100 cyborgs the arena is scaled up by sqrt(n / 90), as
``scripts/bench_sim.sh`` scales it, because its start region holds about 100) for ``--seconds``
of wall time after the world starts. Per node: CPU seconds over the window divided by its length
(cores) and the resident set size at its end (/proc).
Real-time factor: simulated seconds of /clock per wall second over the window. After the graph
stops (arena_sim first, so the others drain what it sent):

- ``recorder_kept``: the MocapFrame messages in the bag over the frames arena_sim published (their
  frame numbers count from 1, so the newest recorded number is the count published);
- ``bridge_took``: the poses the bridge accepted (its shutdown log line) over the poses published
  (the bodies named in the recorded frames, scaled by ``recorder_kept`` if that is below 1);
  ``bridge_received``: those it accepted or rejected by its checks, over the same.

    python benchmarks/bench_graph_scale.py [--sizes 20,50,100,200] [--seconds 30]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", "159")
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

from rosgraph_msgs.msg import Clock

from arena_sim.arena import load_arena
from cyborg_common.stamps import seconds
from cyborg_test_common.graph_harness import Probe, wait_until
from cyborg_test_common.proc_stats import cpu_seconds, rss_mb
from swarm_bag.bag import Bag
from swarm_experiment.graph import ARENA_SIM, BRIDGE, SimExperiment, sim_graph
from swarm_experiment.processes import ProcessGraph
from swarm_experiment.sim_run import free_udp_ports

WARM_UP = 3.0  # s of wall time after the world starts before the window opens
BRIDGED = re.compile(r"bridged (\d+) poses; dropped (\d+) poses")
FRAME_TOPIC = "/mocap/frame"


def arena_for(n: int, work: Path) -> str:
    """The paper arena, scaled by sqrt(n / 90) above 100 cyborgs (a YAML file in ``work``)."""
    if n <= 100:
        return "paper"
    scaled = load_arena("paper").scaled(math.sqrt(n / 90))
    return str(scaled.to_yaml(work / f"{scaled.name}.yaml"))


def measure(n: int, window: float, work: Path) -> dict:
    """The graph of ``n`` cyborgs over ``window`` s of wall time."""
    exp = SimExperiment(cyborgs=n, seed=1, duration=1e6, arena=arena_for(n, work))
    bag = work / f"bag_{n}"
    nodes = sim_graph(exp, bag, *free_udp_ports(2))
    probe = Probe("scale_bench")
    clock = probe.subscribe("/clock", Clock, 10)
    try:
        with ProcessGraph(work / f"logs_{n}") as graph:
            procs = dict(
                zip(
                    [s.name for s in nodes[:-1]],
                    graph.start_all(nodes[:-1], timeout=90),
                    strict=True,
                )
            )
            procs[ARENA_SIM] = graph.start_all(nodes[-1:], timeout=90)[0]
            procs[ARENA_SIM].wait_for_output("world started", timeout=90)
            wait_until(lambda: clock, 30, "/clock")
            time.sleep(WARM_UP)
            cpu0 = {name: cpu_seconds([p.pid]) for name, p in procs.items()}
            wall0, sim0 = time.monotonic(), seconds(clock[-1].clock)
            time.sleep(window)
            wall = time.monotonic() - wall0
            cores = {name: (cpu_seconds([p.pid]) - cpu0[name]) / wall for name, p in procs.items()}
            rss = {name: rss_mb([p.pid]) for name, p in procs.items()}
            rtf = (seconds(clock[-1].clock) - sim0) / wall
    finally:
        probe.close()
    recorded = Bag(bag)
    numbers, poses = [], 0
    for record in recorded.records([FRAME_TOPIC]):
        frame = recorded.deserialize(record)
        numbers.append(frame.frame_number)
        poses += len(frame.body_names)
    kept = len(set(numbers)) / max(numbers)
    taken, dropped = map(int, BRIDGED.search(procs[BRIDGE].output()).groups())
    return {
        "cyborgs": n,
        "window_s": round(wall, 1),
        "real_time_factor": round(rtf, 3),
        "cores_total": round(sum(cores.values()), 2),
        "cores": {name: round(c, 3) for name, c in cores.items()},
        "rss_mb_total": round(sum(rss.values())),
        "rss_mb": {name: round(m) for name, m in rss.items()},
        "mocap_frames_published": max(numbers),
        "recorder_kept": round(kept, 4),
        "bridge_took": round(taken * kept / poses, 4),
        # what the bridge received and rejected (checks), of the poses published: 1 = none lost
        "bridge_received": round((taken + dropped) * kept / poses, 4),
    }


def main() -> None:
    """Measure each size and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="20,50,100,200")
    ap.add_argument("--seconds", type=float, default=30.0, help="s of wall time measured per size")
    args = ap.parse_args()
    results = {}
    with tempfile.TemporaryDirectory(prefix="bench_graph_scale_") as work:
        for n in map(int, args.sizes.split(",")):
            r = results[str(n)] = measure(n, args.seconds, Path(work))
            busiest = max(r["cores"], key=r["cores"].get)
            print(
                f"{n:>4} cyborgs: x{r['real_time_factor']} real time, {r['cores_total']} cores "
                f"(most: {busiest} {r['cores'][busiest]}), {r['rss_mb_total']} MB; mocap "
                f"taken {r['bridge_took']:.2%}, recorded {r['recorder_kept']:.2%}",
                flush=True,
            )
    print(json.dumps({"graph_scale": results}))


if __name__ == "__main__":
    main()
