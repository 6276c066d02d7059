"""The bridge's estimator per mocap frame (us), on a stream like the lab's: n bodies walking at
2 cm/s inside the field, 1 mm marker noise, 100 Hz, a body missing from 1 % of frames.

- ``frame``: :meth:`SwarmEstimator.add_frame`, one frame at a time, as the node takes each
  MocapFrame message;
- ``frame_and_state``: the same and a snapshot after each frame, as the node publishes on frame;
- ``block``: :meth:`SwarmEstimator.add_block` on a physics step's frames (5 at 20 Hz) with the
  state after each, as the headless graph takes them (per frame);
- ``snapshot``: one state with every body's velocity regression.

    python benchmarks/bench_estimator.py [--bodies 20,100] [--frames 3000] [--block 5]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from cyborg_common.arena_frame import arena_frame_from_values
from cyborg_common.mocap_frame import PoseBlock, PoseFrame
from cyborg_common.swarm import swarm_from_values
from mocap_bridge.estimator import estimator_from_values
from swarm_experiment.graph import BRIDGE, SimExperiment, sim_graph

RATE = 100.0  # Hz, a VICON system's usual rate


def stream(n: int, frames: int, seed: int = 1) -> tuple[PoseBlock, list[PoseFrame]]:
    """The frames, as one block over every body and as the frames a driver sends (the bodies it
    sees)."""
    rng = np.random.default_rng(seed)
    heading = rng.uniform(-np.pi, np.pi, n) + np.cumsum(rng.normal(0, 0.02, (frames, n)), axis=0)
    step = 0.02 / RATE * np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    position = np.zeros((frames, n, 3))
    position[..., :2] = rng.uniform(1.0, 2.5, (n, 2)) + np.cumsum(step, axis=0)
    position[..., :2] += rng.normal(0, 0.001, (frames, n, 2))
    orientation = np.zeros((frames, n, 4))
    orientation[..., 2], orientation[..., 3] = np.sin(heading / 2), np.cos(heading / 2)
    present = rng.random((frames, n)) > 0.01
    stamps = np.arange(1, frames + 1) / RATE
    bodies = tuple(f"cyborg{i:02d}" for i in range(n))
    block = PoseBlock(stamps, bodies, position, orientation, present)
    shown = [
        PoseFrame(
            float(stamps[f]),
            f,
            tuple(b for b, seen in zip(bodies, present[f], strict=True) if seen),
            position[f, present[f]],
            orientation[f, present[f]],
        )
        for f in range(frames)
    ]
    return block, shown


def measure(n: int, frames: int, block_size: int) -> dict[str, float]:
    """us per frame of each way in, and of a snapshot."""
    values = next(s for s in sim_graph(SimExperiment(cyborgs=n)) if s.name == BRIDGE).values()
    block, shown = stream(n, frames)
    swarm = swarm_from_values(values)

    def estimator():
        return estimator_from_values(values, swarm, arena_frame_from_values(values))

    def per_frame(publish: bool) -> float:
        e = estimator()
        t0 = time.perf_counter()
        for frame in shown:
            e.add_frame(frame, frame.stamp)
            if publish:
                e.snapshot(frame.stamp)
        return (time.perf_counter() - t0) / frames * 1e6

    # the first call loads the compiled rule from numba's cache (a node pays that at start-up)
    estimator().add_frame(shown[0], shown[0].stamp)
    e = estimator()
    t0 = time.perf_counter()
    for start in range(0, frames, block_size):
        part = block.part(start, start + block_size)
        e.add_block(part, part.stamps[-1], now=part.stamps[-1])
    blocks = (time.perf_counter() - t0) / frames * 1e6
    t0 = time.perf_counter()
    for _ in range(200):
        e.snapshot(float(block.stamps[-1]))
    snapshot = (time.perf_counter() - t0) / 200 * 1e6
    return {
        "frame": round(per_frame(False), 1),
        "frame_and_state": round(per_frame(True), 1),
        "block": round(blocks, 1),
        "snapshot": round(snapshot, 1),
    }


def main() -> None:
    """Measure each size and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bodies", default="20,100")
    ap.add_argument("--frames", type=int, default=3000)
    ap.add_argument("--block", type=int, default=5, help="frames per headless block")
    args = ap.parse_args()
    result = {}
    for n in map(int, args.bodies.split(",")):
        result[str(n)] = measure(n, args.frames, args.block)
        print(f"{n:>5} bodies, us per frame: {result[str(n)]}", flush=True)
    print(json.dumps({"us_per_frame": result}))


if __name__ == "__main__":
    main()
