"""Headless real-time factor of arena_sim's engine (simulated s per wall s), full model with
mocap emulation at 100 Hz, for 20, 100 and 1000 insects.

Larger swarms get the paper arena scaled to the same density (n / 20 times the area). Load:
every 0.5 s each insect receives a random left, right or cercal pulse with probability 0.2,
about what a TGI swarm's followers get.

    python benchmarks/bench_sim.py [--sizes 20,100,1000] [--seconds S] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from arena_sim.arena import Arena, arena_file
from arena_sim.engine import ArenaEngine
from arena_sim.mocap import MocapParams
from arena_sim.model import InsectModel
from arena_sim.world import DEFAULTS
from cyborg_common.parameter import from_values

SIM_SECONDS = {20: 120.0, 100: 40.0, 1000: 10.0}


def engine_for(n: int, seed: int = 1) -> ArenaEngine:
    """The engine arena_sim builds from config/, on the paper arena scaled to n insects."""
    values = DEFAULTS.load()
    arena = Arena.load(arena_file("paper"))
    if n > 20:
        arena = arena.scaled(math.sqrt(n / 20), grid_resolution=0.02)
    return ArenaEngine(
        arena,
        from_values(InsectModel, values),
        n,
        seed,
        dt=values["physics_dt"],
        mocap=from_values(MocapParams, values),
    )


def measure(n: int, sim_seconds: float) -> float:
    """Simulated seconds per wall second of ``n`` insects under a TGI-like pulse load."""
    engine = engine_for(n)
    rng = np.random.default_rng(2)
    next_pulse = 0.0
    t0 = time.perf_counter()
    while engine.t < sim_seconds:
        if engine.t >= next_pulse:
            next_pulse += 0.5
            for i in np.flatnonzero(rng.random(n) < 0.2):
                engine.apply_stimulus(int(i), int(rng.integers(3)), 2.0, 0.5, 50.0)
        engine.step()
    return engine.t / (time.perf_counter() - t0)


def main() -> None:
    """Measure each size and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="20,100,1000")
    ap.add_argument(
        "--seconds",
        type=float,
        help="simulated s per size (default: 120, 40, 10 for 20, 100, 1000)",
    )
    ap.add_argument("--out", help="write the figures as JSON here too")
    args = ap.parse_args()
    rtf = {}
    for n in map(int, args.sizes.split(",")):
        rtf[str(n)] = round(measure(n, args.seconds or SIM_SECONDS.get(n, 10.0)), 2)
        print(f"{n:>5} insects: {rtf[str(n)]:8.2f} x real time", flush=True)
    result = {"rtf": rtf}
    print(json.dumps(result))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    sys.exit(main())
