"""A batch command end to end (start-up, trials and figures included), wall clock: the 2-trial
TGI batch in this process and the paper's 30-trial comparison on 2 workers (#37's targets: at
least 60x real time, at most 60 s).

- ``batch``: ``scripts/batch.sh --trials T --algorithms tgi --jobs 0``, its real-time factor
  (the trials' simulated seconds over the command's wall seconds), and what its time went to:
  the interpreter's start-up with the batch's imports, the same trials run alone in this
  process, and the rest (figures, pages, set-up);
- ``comparison``: ``scripts/batch.sh --trials C --algorithms tgi,boids,individual --jobs 2``,
  its wall seconds (skipped with ``--comparison-trials 0``).

    python benchmarks/bench_batch.py [--trials 2] [--duration 300] [--comparison-trials 10]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from swarm_experiment.execution import headless_trial
from swarm_experiment.trials import Trial

ROOT = Path(__file__).resolve().parents[1]


def timed_batch(argv: list[str], out: Path) -> float:
    """Wall seconds of ``scripts/batch.sh argv --out out``; RuntimeError if it fails."""
    start = time.perf_counter()
    done = subprocess.run(
        ["bash", str(ROOT / "scripts/batch.sh"), *argv, "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"batch {' '.join(argv)} failed: {done.stderr[-2000:]}")
    return wall


def main() -> None:
    """Time the batch and the comparison; print the figures (JSON, last line)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=2)
    ap.add_argument("--duration", type=float, default=300.0, help="s per trial at most")
    ap.add_argument("--comparison-trials", type=int, default=10, help="0: skip the comparison")
    args = ap.parse_args()
    figures: dict[str, object] = {"duration_s": args.duration}
    with tempfile.TemporaryDirectory() as tmp:
        duration = ["--duration", f"{args.duration:g}"]
        argv = ["--trials", str(args.trials), "--algorithms", "tgi", "--jobs", "0", *duration]
        wall = timed_batch(argv, Path(tmp) / "batch")
        # a trial that ends early (the swarm gathered) simulates less: count what it ran
        summary = json.loads((Path(tmp) / "batch" / "summary.json").read_text())
        simulated = sum(r["duration_s"] for r in summary["algorithms"]["tgi"]["runs"])
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import swarm_experiment.batch"], check=True)
        start_up = time.perf_counter() - start
        start = time.perf_counter()
        for seed in range(1, args.trials + 1):
            headless_trial(Trial("tgi", seed, "paper", args.duration))
        trials = time.perf_counter() - start
        # the parts are timed apart, so on a loaded machine they need not add up to the wall
        parts = {
            "start-up and imports": start_up,
            "trials": trials,
            "the rest (figures, pages, set-up)": max(wall - start_up - trials, 0.0),
        }
        figures["batch"] = {
            "trials": args.trials,
            "wall_s": round(wall, 3),
            "simulated_s": round(simulated, 3),
            "real_time_factor": round(simulated / wall, 2),
            "share": {k: round(v / sum(parts.values()), 3) for k, v in parts.items()},
        }
        print(f"batch of {args.trials}: {wall:.1f} s wall, {simulated / wall:.1f}x", flush=True)
        if args.comparison_trials:
            argv = ["--trials", str(args.comparison_trials), "--algorithms", "tgi,boids,individual"]
            wall = timed_batch([*argv, "--jobs", "2", *duration], Path(tmp) / "comparison")
            figures["comparison"] = {"trials": 3 * args.comparison_trials, "wall_s": round(wall, 1)}
            print(f"comparison of {3 * args.comparison_trials}: {wall:.1f} s wall", flush=True)
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
