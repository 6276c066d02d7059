"""Wall time of headless trials (the batch's transport), 20 cyborgs on the paper arena, and where
a TGI trial's time goes.

Each trial is ``swarm_experiment.execution.run_trial`` for the full duration (no early stop on
arrival), so every trial does the same amount of work; one process, no pool. The profile runs one
more TGI trial with each node's core timed (wall time spent in it, less what it calls of another
core's): the share of the trial each takes, so a figure short of its target says what bounds it.

    python benchmarks/bench_headless.py [--algorithms tgi,boids,individual] [--duration 300]
                                        [--seed 1]
"""

from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict
from collections.abc import Callable
from typing import Any

from arena_sim.mocap import MocapEmulator
from arena_sim.world import step_world
from backpack_radio.driver import RadioDriver
from mocap_bridge.estimator import SwarmEstimator
from stim_tracker.tracker import Tracker
from swarm_experiment import headless
from swarm_experiment.execution import run_trial
from tgi_planner.factory import PlanningRound

# (owner, attribute, the core it is part of): what the profile times
TIMED: tuple[tuple[Any, str, str], ...] = (
    (headless, "step_world", "arena_sim: insects and physics"),
    (MocapEmulator, "frames", "arena_sim: emulated mocap"),
    (SwarmEstimator, "add_block", "mocap_bridge: poses in"),
    (SwarmEstimator, "snapshot", "mocap_bridge: states with velocities"),
    (PlanningRound, "plan", "planners"),
    (Tracker, "decide_round", "stim_tracker"),
    (RadioDriver, "tick", "backpack_radio"),
    (RadioDriver, "send_pending", "backpack_radio"),
    (RadioDriver, "submit", "backpack_radio"),
)
assert headless.step_world is step_world  # the headless graph steps the world through it


def profile(duration: float, seed: int) -> dict[str, float]:
    """The share of a TGI trial's wall time each core takes (exclusive), and the rest."""
    spent: dict[str, float] = defaultdict(float)
    inner: list[float] = []

    def timed(f: Callable[..., Any], label: str) -> Callable[..., Any]:
        def call(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            inner.append(0.0)
            try:
                return f(*args, **kwargs)
            finally:
                dt = time.perf_counter() - t0
                spent[label] += dt - inner.pop()
                if inner:
                    inner[-1] += dt

        return call

    originals = [(owner, name, getattr(owner, name)) for owner, name, _ in TIMED]
    for (owner, name, label), (_, _, f) in zip(TIMED, originals, strict=True):
        setattr(owner, name, timed(f, label))
    try:
        t0 = time.perf_counter()
        run_trial("tgi", seed, "paper", duration, stop_when_arrived=False)
        total = time.perf_counter() - t0
    finally:
        for owner, name, f in originals:
            setattr(owner, name, f)
    shares = {
        label: round(s / total, 3) for label, s in sorted(spent.items(), key=lambda kv: -kv[1])
    }
    shares["the rest (wiring, set-up, recording)"] = round(1 - sum(spent.values()) / total, 3)
    return shares


def main() -> None:
    """Time one full trial per algorithm, profile a TGI one, and print the figures."""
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
    shares = profile(args.duration, args.seed)
    print("  a TGI trial's time: " + ", ".join(f"{k} {v:.0%}" for k, v in shares.items()))
    print(json.dumps({"duration_s": args.duration, "wall_s": seconds, "tgi_profile": shares}))


if __name__ == "__main__":
    main()
