"""How fast rclpy converts a swarm state: primitive arrays (SwarmState) vs a nested sequence.

rclpy turns a Python message into C and CDR on publish, and back on take; for a sequence of
nested messages it does so element by element in Python. The nested stand-in is
geometry_msgs/PoseArray (7 float64 per element, fewer than a cyborg's 9 float64 + 3 ints, so the
nested figure is a lower bound). Each figure is one full cycle per message: build from numpy,
serialize, deserialize, back to numpy arrays, as a publisher and a subscriber do.

    python benchmarks/bench_msg_layout.py [--sizes 20,100,1000] [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from geometry_msgs.msg import Pose, PoseArray
from rclpy.serialization import deserialize_message, serialize_message

from cyborg_common.swarm_state import SwarmArrays, fill_msg, from_msg
from cyborg_msgs.msg import SwarmState


def arrays_cycle(state: SwarmArrays) -> None:
    """One publish-and-take cycle of the primitive-array SwarmState."""
    from_msg(deserialize_message(serialize_message(fill_msg(SwarmState(), state)), SwarmState))


def nested_cycle(state: SwarmArrays) -> None:
    """The same cycle through a nested sequence (geometry_msgs/PoseArray)."""
    msg = PoseArray()
    poses = []
    for x, y, h in zip(state.x.tolist(), state.y.tolist(), state.heading.tolist(), strict=True):
        p = Pose()
        p.position.x, p.position.y = x, y
        p.orientation.z, p.orientation.w = np.sin(h / 2), np.cos(h / 2)
        poses.append(p)
    msg.poses = poses
    back = deserialize_message(serialize_message(msg), PoseArray)
    np.array([(p.position.x, p.position.y, p.orientation.z, p.orientation.w) for p in back.poses])


def per_message_us(fn, state: SwarmArrays, repeat: int) -> float:
    """Microseconds per cycle of ``fn``, the best of ``repeat`` runs."""
    fn(state)
    best = float("inf")
    for _ in range(5):  # best of 5 batches: the least disturbed by other load
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn(state)
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best * 1e6


def main() -> None:
    """Measure both layouts at each size and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="20,100,1000")
    ap.add_argument("--repeat", type=int, default=200)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    results = {}
    print(f"{'cyborgs':>8} {'arrays us':>10} {'nested us':>10} {'nested/arrays':>14}")
    for n in map(int, args.sizes.split(",")):
        s = SwarmArrays.empty(n)
        for name in (
            "x",
            "y",
            "heading",
            "vx",
            "vy",
            "speed",
            "moving_direction",
            "last_valid_pose_time",
        ):
            getattr(s, name)[:] = rng.normal(size=n)
        repeat = max(5, args.repeat * 20 // n)
        a = per_message_us(arrays_cycle, s, repeat)
        b = per_message_us(nested_cycle, s, repeat)
        results[n] = {"arrays_us": round(a, 1), "nested_us": round(b, 1), "ratio": round(b / a, 1)}
        print(f"{n:>8} {a:>10.1f} {b:>10.1f} {b / a:>14.1f}")
    print(json.dumps({"msg_layout": results}))


if __name__ == "__main__":
    main()
