"""A batch's summary: the mean and spread of every measure per algorithm, the shares of trials
where an event happened, and per swept value; outcomes put back in trial order, so the summary
is the same however the trials ran."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .arrival import enough_in_area
from .metrics import IN_GOAL_AREA, MEASURES
from .trials import Overrides, Trial

__all__ = ["SHARES", "SWEEP_MEASURES", "Outcomes", "summarise", "sweep_measures", "sweep_summary"]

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
        self._by: dict[tuple[Overrides, str], list[tuple[tuple[int, int], dict]]] = {}

    def add(self, trial: Trial, column: str, metrics: dict) -> None:
        """A finished trial's metrics, with its arena and sensing."""
        order = (self.arenas.index(trial.arena), trial.seed)
        record = {**metrics, "arena": trial.arena, "sensing": trial.sensing}
        self._by.setdefault((trial.overrides, column), []).append((order, record))

    def results(self, overrides: Overrides, columns: Sequence[str]) -> dict[str, list[dict]]:
        """Each column's metrics under ``overrides``, in arena and seed order."""
        return {
            c: [m for _, m in sorted(self._by[(overrides, c)], key=lambda om: om[0])]
            for c in columns
        }


def summarise(results: dict[str, list[dict]], trials: int) -> dict:
    """Mean and standard deviation of every measure over the runs that have it (a time to an
    event only over those where it happened; the share of runs where it did beside it), and the
    runs, per algorithm."""
    out: dict[str, Any] = {"trials": trials, "algorithms": {}}
    for algorithm, runs in results.items():
        mean, std = {}, {}
        for k in MEASURES:
            values = [r[k] for r in runs if r.get(k) is not None]
            mean[k] = round(float(np.mean(values)), 4) if values else None
            std[k] = round(float(np.std(values)), 4) if values else None
        for event, share in EVENT_SHARES.items():
            mean[share] = round(sum(r.get(event) is not None for r in runs) / len(runs), 3)
        ended_in_area = [r.get(IN_GOAL_AREA) for r in runs]
        mean["swarm_arrived_fraction"] = round(
            sum(f is not None and enough_in_area(f) for f in ended_in_area) / len(runs), 3
        )
        out["algorithms"][algorithm] = {"mean": mean, "std": std, "runs": runs}
    return out


def sweep_measures(sensings: Sequence[str]) -> tuple[str, ...]:
    """What the sweep tables and figures show: with onboard sensing, the position error too."""
    return SWEEP_MEASURES + (ONBOARD_SWEEP_MEASURES if "onboard" in sensings else ())


def sweep_summary(
    outcomes: Outcomes,
    sweeps: Sequence[tuple[str, Sequence[Any]]],
    columns: Sequence[str],
    trials: int,
) -> dict[str, dict[str, dict]]:
    """Per swept parameter and value (as text), each column's summary (:func:`summarise`)."""
    return {
        name: {
            str(v): summarise(outcomes.results(((name, v),), columns), trials)["algorithms"]
            for v in values
        }
        for name, values in sweeps
    }
