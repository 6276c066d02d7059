"""A committed batch's trials run again, headless on the same seeds, each checked against its
committed metrics: the whole records behind a batch's summary, for the analyses that need more
than its metrics (:mod:`.fit_validation`, :mod:`.entanglement_causes`)."""

from __future__ import annotations

import json
import shlex
from dataclasses import replace
from pathlib import Path
from typing import NamedTuple

from cyborg_common.cli import InputError, UsageError

from . import batch
from .execution import run_headless
from .metrics import RunData
from .provenance import commit
from .summary import BatchSummary
from .trials import parse_arenas, plan_trials

__all__ = ["Reproduced", "reproduced"]


class Reproduced(NamedTuple):
    """A batch run again: its summary, its command's words, its arenas and every trial's record
    (in the order the trials were planned)."""

    summary: BatchSummary
    words: list[str]
    arenas: list[str]
    runs: list[RunData]


def _same(a: dict, b: dict) -> bool:
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def reproduced(batch_dir: Path, jobs: int, what: str) -> Reproduced:
    """``batch_dir``'s trials run again; an :class:`InputError` when it holds no batch or a trial
    gives other metrics at this commit, a :class:`UsageError` when its batch is not one of the
    sourced model without a sweep (``what`` names the caller's verb in that message)."""
    try:
        original: BatchSummary = json.loads((batch_dir / "summary.json").read_text())
        command = original["made_by"]["command"]
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(
            f"{batch_dir} holds no batch's summary.json with its command: {exc}"
        ) from None
    words = shlex.split(command)
    try:
        args = batch.parser().parse_args(words[1:])
    except SystemExit:
        raise InputError(f"{batch_dir}'s command is no batch command: {command}") from None
    if args.sweep or args.model or args.graph or "," in args.sensing:
        raise UsageError(
            f"{what} takes a batch of the sourced model, without a sweep, --model, "
            "--graph or two sensings"
        )
    arenas = parse_arenas(args.arenas) if args.arenas else [args.arena]
    algorithms = [a.strip() for a in args.algorithms.split(",") if a.strip()]
    seeds = [args.seed0 + k for k in range(args.trials)]
    trials = [
        replace(t, keep_run=True)  # every record whole
        for t in plan_trials(algorithms, [args.sensing], arenas, seeds, args.duration)
    ]
    committed = {
        (algorithm, r["arena"], r["seed"]): r
        for algorithm, s in original["algorithms"].items()
        for r in s["runs"]
    }
    runs: list[RunData | None] = [None] * len(trials)
    for trial, metrics, run in run_headless(trials, jobs, None):  # in the order they finish
        record = committed.get((trial.algorithm, trial.arena, trial.seed))
        if record is None or not _same(
            {**metrics, "arena": trial.arena, "sensing": trial.sensing}, dict(record)
        ):
            raise InputError(
                f"{batch_dir} does not reproduce at {commit()}: {trial.algorithm} seed "
                f"{trial.seed} on {trial.arena} gives other metrics; run its command again first"
            )
        assert run is not None  # keep_run: the whole record
        runs[trials.index(trial)] = run
    return Reproduced(original, words, arenas, [r for r in runs if r is not None])
