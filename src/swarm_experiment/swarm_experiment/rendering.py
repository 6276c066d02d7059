"""A batch's pages and figures: the summary table with the paper comparison, the sweep tables,
the trials that did not arrive (drawn), and the comparison figures; written again from a
summary.json when the renderer changes after the trials ran."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from . import figures
from .comparison import comparison_markdown
from .graph import SimExperiment
from .metrics import IN_GOAL_AREA, MEASURES, RunData, arrived_by, measure
from .summary import SHARES, SWEEP_MEASURES, BatchSummary, sweep_measures

__all__ = [
    "FAILURES",
    "PathKey",
    "cell",
    "failures_markdown",
    "render_again",
    "summary_markdown",
    "sweep_markdown",
    "write_batch_page",
    "write_comparison_figures",
    "write_sweep_page",
]


def made_by_lines(summary: BatchSummary) -> list[str]:
    """Which command at which commit made a summary (none for one made before it was kept)."""
    made_by = summary.get("made_by")
    if not made_by:
        return []
    return [f"Made by `{made_by['command']}` at commit {made_by['commit']}.", ""]


def cell(summary: BatchSummary, algorithm: str, key: str) -> str:
    """One algorithm's figure of a summary as its tables show it: a share of the trials as a
    percentage, a measure as mean +- sd, n/a where no run has it."""
    mean, std = summary["algorithms"][algorithm]["mean"], summary["algorithms"][algorithm]["std"]
    m, s = mean.get(key), std.get(key)
    if key in SHARES:
        return f"{m:.0%}"
    return "n/a" if m is None else (f"{m:.3g} +- {s:.2g}" if s is not None else f"{m:.3g}")


def summary_markdown(summary: BatchSummary) -> str:
    """The summary as a markdown table with its figures."""
    algos = list(summary["algorithms"])
    arenas = summary.get("arenas", [])
    where = (
        f" on each of {len(arenas)} arenas ({arenas[0]} ... {arenas[-1]})"
        if len(arenas) > 1
        else ""
    )
    lines = [
        f"# Batch: {summary['trials']} trials per algorithm{where}",
        "",
        *made_by_lines(summary),
        "| metric | " + " | ".join(algos) + " |",
        "|---|" + "---:|" * len(algos),
    ]
    for k in MEASURES:
        lines.append(f"| {k} | " + " | ".join(cell(summary, a, k) for a in algos) + " |")
    for k in SHARES:  # of the trials
        lines.append(
            f"| {k} (of the trials) | " + " | ".join(cell(summary, a, k) for a in algos) + " |"
        )
    lines += ["", comparison_markdown(summary)]
    lines += ["![autonomy](autonomy.png)", "", "![entanglements](entanglements.png)", ""]
    lines += ["![share of the swarm near the goal](arrival.png)", ""]
    lines += [
        f"![{a} paths]({a}_paths.png) ![{a} minimum distance]({a}_min_distance.png)"
        + (
            f" ![{a} position error]({a}_position_error.png)"
            if summary["algorithms"][a]["runs"][0].get("sensing") == "onboard"
            else ""
        )
        for a in algos
    ]
    return "\n".join(lines) + "\n"


def sweep_markdown(summary: BatchSummary, measures: tuple[str, ...] = SWEEP_MEASURES) -> str:
    """One table per swept parameter: each value's mean of the sweep measures, per algorithm."""
    lines: list[str] = made_by_lines(summary)
    sweeps = summary["sweeps"]
    for name, by_value in sweeps.items():
        algos = list(next(iter(by_value.values())))
        lines += [
            f"## Sweep of {name}",
            "",
            f"| {name} | " + " | ".join(f"{a} {m}" for a in algos for m in measures) + " |",
            "|---:|" + "---:|" * (len(algos) * len(measures)),
        ]
        for value, columns in by_value.items():
            cells = [
                "n/a" if (v := columns[a]["mean"][m]) is None else f"{v:.3g}"
                for a in algos
                for m in measures
            ]
            lines.append(f"| {value} | " + " | ".join(cells) + " |")
        lines += ["", f"![sweep of {name}](sweep_{name}.png)", ""]
    return "\n".join(lines) + "\n"


FAILURES = "## Trials that did not arrive"


def render_again(out: Path) -> None:
    """``out``/summary.md written again from its summary.json by today's renderer, when that
    changed after the batch ran; the section of the trials that did not arrive (drawn from
    rerun trials) is kept as the batch wrote it."""
    summary = json.loads((out / "summary.json").read_text())
    if "sweeps" in summary:
        markdown = sweep_markdown(summary, sweep_measures(summary["sensing"]))
    else:
        page = (out / "summary.md").read_text()
        kept = page[page.index(FAILURES) :] if FAILURES in page else ""
        markdown = summary_markdown(summary) + kept
    (out / "summary.md").write_text(markdown)
    print(f"summary: {out / 'summary.md'}")


PathKey = tuple[str, str, int]
"""A trial's column of the summary, arena and seed: what its kept paths are filed under."""


def failures_markdown(summary: BatchSummary, paths: dict[PathKey, RunData], out: Path) -> str:
    """The trials whose leader never reached the goal region or whose swarm did not end in the
    goal area, per algorithm, listed and drawn, every one, on one sheet of paths per algorithm
    (``failed_<algorithm>.png``), from the ``paths`` each trial kept as it ran."""
    lines = [FAILURES, ""]
    for algorithm, data in summary["algorithms"].items():
        failed = [r for r in data["runs"] if not arrived_by(r)]
        lines.append(f"- {algorithm}: {len(failed)} of {len(data['runs'])}")
        if not failed:
            continue
        sheet = figures.PathsSheet(
            len(failed), f"{algorithm}: the trials that did not arrive (paths, final positions)"
        )
        for k, r in enumerate(failed):
            seed = r["seed"]
            assert seed is not None  # a batch's trials have seeds; only a bag's run may not
            share = measure(r, IN_GOAL_AREA)
            short, why = (
                ("leader never in", "the leader never reached the goal region")
                if r["leader_time_to_goal_s"] is None
                else (f"{share:.0%} in", f"{share:.0%} of the swarm in the goal area at the end")
            )
            lines.append(f"  - {r['arena']} seed {seed}: {why}")
            arena = SimExperiment(arena=r["arena"]).loaded_arena
            sheet.draw(
                k,
                paths[(algorithm, r["arena"], seed)],
                f"{r['arena']} s{seed}: {short}",
                arena.rocks,
                (arena.width, arena.height),
            )
        name = f"failed_{algorithm}.png"
        sheet.save(out / name)
        lines.append(f"  ![{name}]({name})")
    return "\n".join(lines) + "\n"


def write_batch_page(
    summary: BatchSummary,
    runs: dict[str, RunData],
    paths: dict[PathKey, RunData],
    out: Path,
) -> str:
    """A batch's figures into ``out`` and its page (returned): the summary table, and over
    several arenas the trials that did not arrive (drawn from their kept ``paths``)."""
    for stale in out.glob("failed_*.png"):  # an earlier batch's, into the same directory
        stale.unlink()
    arenas = summary["arenas"]
    write_comparison_figures(summary, runs, arenas[0], out)
    markdown = summary_markdown(summary)
    if len(arenas) > 1:
        markdown += failures_markdown(summary, paths, out)
    return markdown


def write_sweep_page(
    summary: BatchSummary,
    sweeps: Sequence[tuple[str, Sequence[Any]]],
    measures: tuple[str, ...],
    out: Path,
) -> str:
    """A sweep's figures into ``out`` and its page (returned): one table and figure per swept
    parameter."""
    for name, values in sweeps:
        figures.sweep(name, values, summary["sweeps"][name], measures, out / f"sweep_{name}.png")
    return sweep_markdown(summary, measures)


def write_comparison_figures(
    summary: BatchSummary, runs: dict[str, RunData], arena_name: str, out: Path
) -> None:
    """The autonomy bars, the entanglement boxes and each algorithm's first paths."""
    algos = summary["algorithms"]
    figures.autonomy_bars(
        {
            a: (
                [r["autonomy_leader"] for r in v["runs"]],
                [f for r in v["runs"] if (f := r["autonomy_followers"]) is not None],
            )
            for a, v in algos.items()
        },
        out / "autonomy.png",
    )
    figures.entanglement_box(
        {a: [r["entanglements"] for r in v["runs"]] for a, v in algos.items()},
        out / "entanglements.png",
    )
    figures.arrival_curve({a: v["runs"] for a, v in algos.items()}, out / "arrival.png")
    arena = SimExperiment(arena=arena_name).loaded_arena
    for a, run in runs.items():
        figures.paths(run, out / f"{a}_paths.png", arena.rocks, (arena.width, arena.height))
        figures.min_distance(run, out / f"{a}_min_distance.png")
        if run.estimates is not None:
            figures.position_error(run, out / f"{a}_position_error.png")
