"""A batch's summary: the mean and spread of every measure per algorithm, the shares of trials
where an event happened, and per swept value; outcomes put back in trial order, so the summary
is the same however the trials ran."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NotRequired, TypedDict

import numpy as np

from .arrival import enough_in_area
from .metrics import IN_GOAL_AREA, MEASURES, Metrics, measure
from .trials import Overrides, Trial

__all__ = [
    "SHARES",
    "SWEEP_MEASURES",
    "AlgorithmSummary",
    "BatchSummary",
    "Outcomes",
    "TrialRecord",
    "summarise",
    "sweep_measures",
    "sweep_summary",
]


class TrialRecord(Metrics):
    """A batch trial's metrics, with where and how it ran."""

    arena: str
    sensing: str  # mocap | onboard


class AlgorithmSummary(TypedDict):
    """One algorithm's (or sweep value's) trials: the mean and spread of each measure (None
    where no run has it; the mean also holds the :data:`SHARES` of the trials), and the runs."""

    mean: dict[str, float | None]
    std: dict[str, float | None]
    runs: list[TrialRecord]


class BatchSummary(TypedDict):
    """A batch's summary.json: per algorithm (a batch) or per swept parameter and value (a
    sweep), and how it was made."""

    trials: int
    made_by: NotRequired[dict[str, str]]  # the command and commit (provenance)
    sensing: NotRequired[list[str]]
    algorithms: NotRequired[dict[str, AlgorithmSummary]]
    arenas: NotRequired[list[str]]
    sweeps: NotRequired[dict[str, dict[str, dict[str, AlgorithmSummary]]]]


EVENT_SHARES = {  # a time to an event: the share of runs where it happened
    "leader_time_to_goal_s": "leader_reached_goal_fraction",
    "time_to_gathered_s": "gathered_fraction",
}
SHARES = (*EVENT_SHARES.values(), "swarm_arrived_fraction")  # shares of the trials
SWEEP_MEASURES = ("autonomy_followers", "entanglements", "arrived_fraction")  # in sweep tables
ONBOARD_SWEEP_MEASURES = ("position_error_mean_m", "onboard_tracked")  # with onboard sensing


class Outcomes:
    """Trials' metrics as they finish, by column (an algorithm, with its sensing when several
    run) and overrides, in arena and seed order whatever order they finished in."""

    def __init__(self, arenas: Sequence[str]):
        self.arenas = list(arenas)
        self._by: dict[tuple[Overrides, str], list[tuple[tuple[int, int], TrialRecord]]] = {}

    def add(self, trial: Trial, column: str, metrics: Metrics) -> None:
        """A finished trial's metrics, with its arena and sensing."""
        order = (self.arenas.index(trial.arena), trial.seed)
        record: TrialRecord = {**metrics, "arena": trial.arena, "sensing": trial.sensing}
        self._by.setdefault((trial.overrides, column), []).append((order, record))

    def results(self, overrides: Overrides, columns: Sequence[str]) -> dict[str, list[TrialRecord]]:
        """Each column's metrics under ``overrides``, in arena and seed order."""
        return {
            c: [m for _, m in sorted(self._by[(overrides, c)], key=lambda om: om[0])]
            for c in columns
        }


def summarise(results: dict[str, list[TrialRecord]], trials: int) -> BatchSummary:
    """Mean and standard deviation of every measure over the runs that have it (a time to an
    event only over those where it happened; the share of runs where it did beside it), and the
    runs, per algorithm."""
    algorithms: dict[str, AlgorithmSummary] = {}
    for algorithm, runs in results.items():
        mean: dict[str, float | None] = {}
        std: dict[str, float | None] = {}
        for k in MEASURES:
            values = [v for r in runs if (v := measure(r, k)) is not None]
            mean[k] = round(float(np.mean(values)), 4) if values else None
            std[k] = round(float(np.std(values)), 4) if values else None
        for event, share in EVENT_SHARES.items():
            mean[share] = round(sum(measure(r, event) is not None for r in runs) / len(runs), 3)
        ended_in_area = [measure(r, IN_GOAL_AREA) for r in runs]
        mean["swarm_arrived_fraction"] = round(
            sum(f is not None and enough_in_area(f) for f in ended_in_area) / len(runs), 3
        )
        algorithms[algorithm] = {"mean": mean, "std": std, "runs": runs}
    return {"trials": trials, "algorithms": algorithms}


def sweep_measures(sensings: Sequence[str]) -> tuple[str, ...]:
    """What the sweep tables and figures show: with onboard sensing, the position error too."""
    return SWEEP_MEASURES + (ONBOARD_SWEEP_MEASURES if "onboard" in sensings else ())


def sweep_summary(
    outcomes: Outcomes,
    sweeps: Sequence[tuple[str, Sequence[Any]]],
    columns: Sequence[str],
    trials: int,
) -> dict[str, dict[str, dict[str, AlgorithmSummary]]]:
    """Per swept parameter and value (as text), each column's summary (:func:`summarise`)."""
    return {
        name: {
            str(v): summarise(outcomes.results(((name, v),), columns), trials).get("algorithms", {})
            for v in values
        }
        for name, values in sweeps
    }
