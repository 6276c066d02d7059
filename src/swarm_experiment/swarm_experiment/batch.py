"""batch: seeded trials per algorithm, their summary and the comparison figures.

    batch --trials N --algorithms tgi,boids,individual [--arena NAME] [--duration S] [--jobs J]
          --out DIR

Each trial is the graph of :func:`swarm_experiment.graph.sim_graph` on the headless transport
(:mod:`swarm_experiment.headless`): the nodes' cores, built from the values the nodes would run
with, stepped in their order on simulated time; only DDS is missing. ``--graph`` runs each trial
through the ``sim_run`` executable instead, over real DDS.

Writes DIR/summary.json ({"trials", "algorithms": {name: {"mean", "std", "runs"}}}),
DIR/summary.md and DIR/autonomy.png, DIR/entanglements.png, DIR/<algorithm>_paths.png.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cyborg_common.ros2_run import command

from . import figures
from .graph import SimExperiment, sim_graph
from .headless import HeadlessGraph
from .metrics import MEASURES, RunData, compute_metrics


def run_trial(
    algorithm: str,
    seed: int,
    arena: str = "paper",
    duration: float = 300.0,
    cyborgs: int = 20,
    stop_when_arrived: bool = True,
) -> RunData:
    """One headless trial; the record of what happened, for metrics and figures."""
    exp = SimExperiment(
        algorithm=algorithm, cyborgs=cyborgs, seed=seed, arena=arena, duration=duration
    )
    return HeadlessGraph(sim_graph(exp), algorithm, seed).run(duration, stop_when_arrived)


def _trial(job: tuple[str, int, str, float]) -> tuple[dict, RunData]:
    algorithm, seed, arena, duration = job
    run = run_trial(algorithm, seed, arena, duration)
    return compute_metrics(run), run


def _graph_trial(job: tuple[str, int, str, float], out: Path) -> tuple[dict, None]:
    algorithm, seed, arena, duration = job
    run_dir = out / "graph" / f"{algorithm}_{seed:03d}"
    subprocess.run(
        command(
            "swarm_experiment",
            "sim_run",
            [
                "--algorithm",
                algorithm,
                "--seed",
                str(seed),
                "--arena",
                arena,
                "--duration",
                str(duration),
                "--out",
                str(run_dir),
                "--quiet",
            ],
        ),
        check=True,
    )
    return json.loads((run_dir / "report" / "metrics.json").read_text()), None


def summarise(results: dict[str, list[dict]], trials: int) -> dict:
    """Mean, standard deviation and runs of every numeric metric, per algorithm."""
    out = {"trials": trials, "algorithms": {}}
    for algorithm, runs in results.items():
        numeric = [k for k, v in runs[0].items() if isinstance(v, (int, float)) and k != "seed"]
        mean, std = {}, {}
        for k in numeric:
            values = [r[k] for r in runs if r[k] is not None]
            mean[k] = round(float(np.mean(values)), 4) if values else None
            std[k] = round(float(np.std(values)), 4) if values else None
        reached = [
            r["leader_time_to_goal_s"] for r in runs if r["leader_time_to_goal_s"] is not None
        ]
        mean["leader_time_to_goal_s"] = round(float(np.mean(reached)), 2) if reached else None
        mean["leader_reached_goal_fraction"] = round(len(reached) / len(runs), 3)
        out["algorithms"][algorithm] = {"mean": mean, "std": std, "runs": runs}
    return out


def summary_markdown(summary: dict) -> str:
    """The summary as a markdown table with its figures."""
    algos = list(summary["algorithms"])
    lines = [
        f"# Batch: {summary['trials']} trials per algorithm",
        "",
        "| metric | " + " | ".join(algos) + " |",
        "|---|" + "---:|" * len(algos),
    ]
    for k in MEASURES:
        cells = []
        for a in algos:
            m, s = summary["algorithms"][a]["mean"].get(k), summary["algorithms"][a]["std"].get(k)
            cells.append(
                "n/a" if m is None else (f"{m:.3g} +- {s:.2g}" if s is not None else f"{m:.3g}")
            )
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    lines += ["", "![autonomy](autonomy.png)", "", "![entanglements](entanglements.png)", ""]
    lines += [f"![{a} paths]({a}_paths.png)" for a in algos]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    """Run the trials, write the summary and figures."""
    ap = argparse.ArgumentParser(prog="batch", description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, required=True)
    ap.add_argument("--algorithms", default="tgi,boids,individual")
    ap.add_argument("--arena", default="paper")
    ap.add_argument(
        "--duration", type=float, default=300.0, help="s of simulated time per trial at most"
    )
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed0", type=int, default=1, help="seeds are seed0 .. seed0 + trials - 1")
    ap.add_argument(
        "--graph", action="store_true", help="run each trial through the ROS graph (sim_run.sh)"
    )
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv if argv is not None else sys.argv[1:])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    algorithms = [a.strip() for a in args.algorithms.split(",") if a.strip()]
    jobs = [
        (a, args.seed0 + k, args.arena, args.duration)
        for a in algorithms
        for k in range(args.trials)
    ]
    results: dict[str, list[dict]] = {a: [] for a in algorithms}
    first_run: dict[str, RunData] = {}
    autonomy_groups: dict[str, tuple[list[float], list[float]]] = {a: ([], []) for a in algorithms}
    with tqdm(total=len(jobs), desc="trials", unit="trial") as bar:
        if args.graph:
            outcomes = ((job, _graph_trial(job, out)) for job in jobs)
        else:
            pool = ProcessPoolExecutor(max_workers=max(1, args.jobs))
            outcomes = zip(jobs, pool.map(_trial, jobs))
        for job, (metrics, run) in outcomes:
            results[job[0]].append(metrics)
            autonomy_groups[job[0]][0].append(metrics["autonomy_leader"])
            autonomy_groups[job[0]][1].append(metrics["autonomy_followers"])
            if run is not None and job[0] not in first_run:
                first_run[job[0]] = run
            bar.update()
        if not args.graph:
            pool.shutdown()
    summary = summarise(results, args.trials)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    figures.autonomy_bars(autonomy_groups, out / "autonomy.png")
    figures.entanglement_box(
        {a: [r["entanglements"] for r in results[a]] for a in algorithms}, out / "entanglements.png"
    )
    arena = SimExperiment(arena=args.arena).load_arena()
    for a, run in first_run.items():
        figures.paths(run, out / f"{a}_paths.png", arena.rocks, (arena.width, arena.height))
    (out / "summary.md").write_text(summary_markdown(summary))
    print(summary_markdown(summary))
    print(f"summary: {out / 'summary.json'}")
