"""fit_model: a lab's insects fitted from its bags, as a model profile for the simulator.

    fit_model BAG... --out DIR [--arena NAME]
    fit_model --batch BATCH_DIR --out DIR [--jobs J]   (the loop closed on simulated trials)

Reads each bag's tracks (``/swarm/state``) and acknowledged pulses (``/radio/applied``), fits
what they determine (:mod:`swarm_experiment.model_fit`), and writes:

- ``DIR/arena_sim_lab.yaml``: the profile, only the values the bags determine, each with what
  it rests on; ``sim_run``, ``batch`` and ``calibrate`` take it as ``--model`` FILE;
- ``DIR/fit.md`` and ``DIR/fit.json``: every estimate beside the sourced default and its source
  (``config/model_space.yaml``), or why the bags do not determine it; then, measured without the
  model, habituation (the turned share by recent pulses and by rest), the bodies' overlaps
  with what came before each (a pulse, both walking) and the walking near walls and rocks;
- ``DIR/fit.png``: turned share against amplitude and against the model's responsiveness
  (habituation), the walking and resting bouts, and the turned share against the recent pulses
  (habituation measured without the model; ``fit.md`` tables it by rest too).

The arena (its walls' shelter and its ground's speed scale) is the one the first bag names, or
``--arena``; without one, neither is counted, and the report says so.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from arena_sim.arena import Arena, load_arena
from arena_sim.model import InsectModel
from arena_sim.model_profile import profile_yaml
from arena_sim.model_space import load_model_space
from arena_sim.world import DEFAULTS as ARENA_SIM_DEFAULTS
from cyborg_common.cli import InputError, UsageError, run_cli
from cyborg_common.parameter import from_values
from swarm_bag.bag import Bag

from .entanglement import MIN_EPISODE_S, STIMULATED_WITHIN_S
from .errors import ERRORS
from .insect_measures import ALONG, RECENT_S, WALL_NEAR_M
from .model_fit import MIN_EVENTS, Fit, fit_runs
from .provenance import commit
from .report import recorded_arena, run_from_bag

__all__ = ["PROFILE", "main"]

PROFILE = "arena_sim_lab.yaml"
NO_GOAL = (0.0, 0.0, 0.0)  # a fit judges no goal: the bag need not name one


def _shown(value: float | None) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.4g}"


def report(fit: Fit, sources: dict[str, str], arena: Arena | None, made_by: str) -> str:
    """The fit's page: each estimate beside its default and the default's source."""
    where = f"arena {arena.name}" if arena else "no arena known: walls and ground not counted"
    lines = [
        "# The lab's insects, fitted",
        "",
        f"Made by `{made_by}` at {commit()}; {fit.pulses} acknowledged pulses; {where}. A value "
        f"is fitted from at least {MIN_EVENTS} events; the others stay the sourced default "
        "(`--model` then changes only the fitted ones).",
        "",
        "| parameter | fitted | 95 % interval | events | default | "
        "the default's source or assumption | what the fit rests on |",
        "|---|---:|---:|---:|---:|---|---|",
    ]
    for v in fit.values:
        interval = "-" if v.value is None else f"{_shown(v.low)} to {_shown(v.high)}"
        fitted = _shown(v.value) if v.value is not None else "not determined"
        lines.append(
            f"| `{v.name}` | {fitted} | {interval} | {v.events} | {_shown(v.default)} | "
            f"{sources.get(v.name, '')} | {v.basis} |"
        )
    lines += [
        "",
        "## Habituation, measured",
        "",
        "The share of measured antennal pulses turned to, by what came before each on the same "
        f"insect (no model: the pulses in the {RECENT_S:g} s before it, and the rest since the "
        "last), 95 % bootstrap intervals:",
        "",
    ]
    for by, table in fit.habituation.items():
        lines += [f"| {by} | turned | 95 % interval | pulses |", "|---|---:|---:|---:|"]
        lines += [
            f"| {label} | {_shown(e.value)} | {_shown(e.low)} to {_shown(e.high)} | {e.events} |"
            for label, e in table.items()
        ]
        lines += [""] if table else ["| none measured | - | - | 0 |", ""]
    o = fit.overlaps
    rate = o.episodes / o.insect_hours if o.insect_hours > 0 else math.nan
    lines += [
        "## Bodies overlapping, and what came before",
        "",
        f"{o.episodes} episodes of two bodies overlapping for at least {MIN_EPISODE_S:g} s (as "
        f"the batch counts entanglements, Fig. 4b) in {o.insect_hours:.3g} insect-hours tracked: "
        f"{_shown(rate)} an insect-hour"
        + (
            f"; {o.runs_without_headings} run(s) recorded no headings to place bodies by."
            if o.runs_without_headings
            else "."
        ),
        "",
        "| before the overlap | share | 95 % interval | episodes |",
        "|---|---:|---:|---:|",
    ]
    for label, e in (
        (f"either insect pulsed in the {STIMULATED_WITHIN_S:g} s before", o.pulsed),
        (f"both walking {MIN_EPISODE_S:g} s before", o.both_walking),
    ):
        lines.append(
            f"| {label} | {_shown(e.value)} | {_shown(e.low)} to {_shown(e.high)} | {e.events} |"
        )
    w = fit.walls
    lines += [
        "",
        "## Walking near walls and rocks, measured",
        "",
        f"Undisturbed walking with the centre within {WALL_NEAR_M * 100:g} cm of a wall or rock "
        f"(no model; the arena known): each visit, and the share of it moving within "
        f"{math.degrees(ALONG):g} deg of the surface's tangent.",
        "",
        "| measure | value | 95 % interval | events |",
        "|---|---:|---:|---:|",
    ]
    for label, e in (
        ("a visit lasts (s)", w.visit),
        ("share of a visit moving along the surface", w.along),
        ("share of an insect's walking time near walls and rocks (insects)", w.near_share),
    ):
        lines.append(
            f"| {label} | {_shown(e.value)} | {_shown(e.low)} to {_shown(e.high)} | {e.events} |"
        )
    return "\n".join([*lines, "", "![the fit](fit.png)", ""])


def figure(fit: Fit, out: Path) -> None:
    """Turned share against amplitude and against responsiveness; the bouts' lengths; the
    turned share against the recent pulses (habituation, measured)."""
    fig, axes = plt.subplots(1, 4, figsize=(17, 3.8))
    r = np.array(fit.responses, dtype=float).reshape(-1, 3)
    for ax, column, label in ((axes[0], 0, "amplitude (V)"), (axes[1], 2, "responsiveness R(H)")):
        ax.set_xlabel(label)
        ax.set_ylabel("share of isolated antennal pulses turned")
        known = r[np.isfinite(r[:, column])] if len(r) else r
        if len(known):
            edges = np.unique(np.quantile(known[:, column], np.linspace(0, 1, 6)))
            index = np.clip(np.searchsorted(edges, known[:, column], side="right") - 1, 0, None)
            for k in np.unique(index):
                chosen = known[index == k]
                ax.plot(chosen[:, column].mean(), chosen[:, 1].mean(), "o", color="tab:blue")
                ax.annotate(str(len(chosen)), (chosen[:, column].mean(), chosen[:, 1].mean()))
        ax.set_ylim(0, 1)
    for walking, colour in ((True, "tab:green"), (False, "tab:grey")):
        lengths = [b.duration for b in fit.bouts if b.walking == walking]
        if lengths:
            axes[2].hist(
                lengths,
                bins=30,
                alpha=0.6,
                color=colour,
                label=f"{'walking' if walking else 'resting'} ({len(lengths)})",
            )
    axes[2].set_xlabel("bout (s)")
    axes[2].set_ylabel("bouts")
    if fit.bouts:
        axes[2].legend()
    recent = fit.habituation.get("recent pulses", {})
    for k, e in enumerate(recent.values()):
        spread = [[max(e.value - e.low, 0.0)], [max(e.high - e.value, 0.0)]]
        axes[3].errorbar([k], [e.value], yerr=spread, fmt="o", color="tab:blue", capsize=3)
        axes[3].annotate(str(e.events), (k, e.value))
    axes[3].set_xticks(range(len(recent)), list(recent))
    axes[3].set_xlabel(f"pulses in the {RECENT_S:g} s before")
    axes[3].set_ylabel("share of antennal pulses turned")
    axes[3].set_ylim(0, 1)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fit_bags(args: argparse.Namespace) -> None:
    """Fit the bags ``args`` name and write the profile, the page and the figure."""
    if (args.out / PROFILE).exists():
        raise UsageError(f"{args.out / PROFILE} exists already; choose another --out")
    default = from_values(InsectModel, ARENA_SIM_DEFAULTS.load())
    bags = [Bag(path) for path in args.bags]
    try:
        arena = load_arena(args.arena) if args.arena else recorded_arena(bags[0])
        runs = [run_from_bag(bag, NO_GOAL, None, None, fixed_goal=True) for bag in bags]
    except ValueError as exc:
        raise InputError(str(exc)) from exc
    if not any(len(run.times) > 1 for run in runs):
        raise InputError("the bags hold no swarm states to fit: record /swarm/state")
    made_by = " ".join(["fit_model", *args.argv])
    write_fit(fit_runs(runs, default, arena), default, arena, made_by, args.out)


def write_fit(fit: Fit, default: InsectModel, arena: Arena | None, made_by: str, out: Path) -> Path:
    """The profile (its path returned), fit.json, fit.md and fit.png of ``fit`` in ``out``."""
    sources = {d.name: d.reason for d in load_model_space(default).values()}
    out.mkdir(parents=True, exist_ok=True)
    fitted = {f"model.{v.name}": v.value for v in fit.values if v.value is not None}
    comments = {
        f"model.{v.name}": f"fitted: {v.low:.4g} to {v.high:.4g} (95 %), {v.events} events; "
        f"default {v.default:g}"
        for v in fit.values
        if v.value is not None
    }
    header = f"# {made_by}, at {commit()}: only what the records determine (fit.md says why)\n"
    (out / PROFILE).write_text(header + profile_yaml(fitted, comments))
    (out / "fit.json").write_text(
        json.dumps(
            {"made_by": made_by, "pulses": fit.pulses, "values": [v._asdict() for v in fit.values]},
            indent=1,
        )
        + "\n"
    )
    (out / "fit.md").write_text(report(fit, sources, arena, made_by))
    figure(fit, out / "fit.png")
    print(f"fit_model: {len(fitted)} of {len(fit.values)} values fitted; {out / PROFILE}")
    for v in fit.values:
        shown = _shown(v.value) if v.value is not None else "not determined"
        print(f"  {v.name}: {shown} ({v.events} events)")
    return out / PROFILE


def main(argv: list[str] | None = None) -> int:
    """Fit the bags; the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="fit_model", description=__doc__.split("\n\n")[0])
    ap.add_argument("bags", nargs="*", metavar="BAG")
    ap.add_argument(
        "--out", type=Path, required=True, help="directory for the profile and its report"
    )
    ap.add_argument(
        "--arena",
        help="the arena the bags were recorded on (default: the first bag's, as it says)",
    )
    ap.add_argument(
        "--batch",
        type=Path,
        metavar="DIR",
        help="instead of bags: a batch's output; fit its trials, run it again with the fit and "
        "set the two side by side (swarm_experiment.fit_validation)",
    )
    ap.add_argument("--jobs", type=int, default=2, help="with --batch: local workers")
    args = ap.parse_args(argv)
    args.argv = argv
    if bool(args.bags) == bool(args.batch):
        ap.error("give the bags to fit, or --batch DIR, not both")
    if args.batch:
        from .fit_validation import validate  # here: it imports this module (write_fit)

        return run_cli("fit_model", lambda: validate(args.batch, args.out, args.jobs, argv), ERRORS)
    return run_cli("fit_model", lambda: fit_bags(args), ERRORS)


if __name__ == "__main__":
    sys.exit(main())
