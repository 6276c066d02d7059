"""CPU and memory of the two ways to host follower planners, on a live 20 Hz swarm state.

One process per follower (``follower_planner`` x N) against all followers in one process
(``swarm_planners``). A publisher in this process sends a swarm state of N+1 cyborgs at 20 Hz;
CPU is the processes' user+system time over the measuring window (from /proc), memory their
summed resident set size.

    python benchmarks/bench_planner_hosting.py [--followers 19] [--seconds 10]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", "157")
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm_state import fill_msg
from cyborg_msgs.msg import PlanRound, SwarmState
from cyborg_test_common.graph_harness import Graph, Probe, wait_until
from cyborg_test_common.proc_stats import cpu_seconds, proc_tree, rss_mb
from cyborg_test_common.swarm_factory import swarm


def plan_count(rounds: list[PlanRound]) -> int:
    """The plans in ``rounds``."""
    return sum(len(r.cyborg_id) for r in list(rounds))


def measure(mode: str, followers: int, seconds: float, log_dir: Path) -> dict:
    """CPU, memory and plan rate of one way of hosting the planners."""
    graph, probe = Graph(log_dir), Probe("bench_probe")
    try:
        rounds = probe.subscribe("/swarm/plans", PlanRound, RELIABLE)
        pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
        size = ["-p", f"swarm.size:={followers + 1}"]
        if mode == "processes":
            procs = [
                graph.run(
                    "tgi_planner",
                    "follower_planner",
                    "--ros-args",
                    *size,
                    "-p",
                    f"follower_id:={i}",
                    "-r",
                    f"__node:=follower_planner_{i:02d}",
                )
                for i in range(1, followers + 1)
            ]
        else:
            procs = [graph.run("tgi_planner", "swarm_planners", "--ros-args", *size)]
        probe.wait_for_subscribers("/swarm/state", len(procs), timeout=120)
        cyborgs = [(k, 0.2 * (k % 5), 0.2 * (k // 5), 0.1 * k) for k in range(followers + 1)]
        stamp = [0.0]

        def tick() -> None:
            stamp[0] += 0.05
            pub.publish(fill_msg(SwarmState(), swarm(cyborgs, stamp=stamp[0])))

        t_next = time.monotonic()
        wait_until(
            lambda: tick() or len({c for r in list(rounds) for c in r.cyborg_id}) >= followers,
            60,
            "plans from all",
        )
        pids = [q for p in procs for q in proc_tree(p.pid)]
        cpu0, t0, n0 = cpu_seconds(pids), time.monotonic(), plan_count(rounds)
        while time.monotonic() - t0 < seconds:
            t_next += 0.05
            tick()
            time.sleep(max(0.0, t_next - time.monotonic()))
        elapsed = time.monotonic() - t0
        return {
            "cpu_cores": round((cpu_seconds(pids) - cpu0) / elapsed, 3),
            "rss_mb": round(rss_mb(pids), 1),
            "plans_per_s": round((plan_count(rounds) - n0) / elapsed, 1),
            "processes": len(pids),
        }
    finally:
        graph.stop_all()
        probe.close()


def main() -> None:
    """Measure both hostings and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--followers", type=int, default=19)
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    log_dir = Path(os.environ.get("TMPDIR", "/tmp")) / "bench_planner_hosting"
    log_dir.mkdir(exist_ok=True)
    results = {
        mode: measure(mode, args.followers, args.seconds, log_dir)
        for mode in ("processes", "one_process")
    }
    for mode, r in results.items():
        print(
            f"{mode:>12}: {r['cpu_cores']:.2f} cores, {r['rss_mb']:.0f} MB, "
            f"{r['plans_per_s']:.0f} plans/s, "
            f"{r['processes']} processes"
        )
    print(json.dumps({"planner_hosting": results}))


if __name__ == "__main__":
    main()
