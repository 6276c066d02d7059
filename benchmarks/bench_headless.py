"""Wall time of headless trials (the batch's transport), 20 cyborgs on the paper arena.

Each trial is ``swarm_experiment.execution.run_trial`` for the full duration (no early stop on
arrival), so every trial does the same amount of work; one process, no pool.

    python benchmarks/bench_headless.py [--algorithms tgi,boids,individual] [--duration 300]
                                        [--seed 1]
"""

from __future__ import annotations

import argparse
import json
import time

from swarm_experiment.execution import run_trial


def main() -> None:
    """Time one full trial per algorithm and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--algorithms", default="tgi,boids,individual")
    ap.add_argument("--duration", type=float, default=300.0, help="simulated s per trial")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    seconds = {}
    for algorithm in args.algorithms.split(","):
        t0 = time.perf_counter()
        run_trial(algorithm, args.seed, "paper", args.duration, stop_when_arrived=False)
        seconds[algorithm] = round(time.perf_counter() - t0, 2)
        print(
            f"{algorithm:>10}: {seconds[algorithm]:6.2f} s wall per {args.duration:g} s trial",
            flush=True,
        )
    print(json.dumps({"duration_s": args.duration, "wall_s": seconds}))


if __name__ == "__main__":
    main()
