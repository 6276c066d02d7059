"""The paper's comparison, as a table of predictions beside the paper's figures (pure + scipy).

Each row compares two samples over the trials of a batch with TGI, BOIDS and individual control:
mean +- sd of each, their ratio where the paper states one, and a two-sided Mann-Whitney U
p-value (scipy.stats), the test for two small samples that assumes no distribution.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import mannwhitneyu

from .metrics import measure
from .summary import BatchSummary

__all__ = ["ALGORITHMS", "ROWS", "comparison_markdown", "finding_holds"]

ALGORITHMS = ("tgi", "boids", "individual")


def finding_holds(condition: Sequence[Any], value: float) -> bool:
    """Whether a finding's condition holds at ``value``: ("<", v), (">=", v) or ("between", lo,
    hi); ValueError for another (the screening's outputs and the declared fit's held-out
    findings are judged by this one rule)."""
    op, *limits = condition
    if op == "<":
        return value < limits[0]
    if op == ">=":
        return value >= limits[0]
    if op == "between":
        return limits[0] <= value <= limits[1]
    raise ValueError(f"unknown finding condition {op!r}")


@dataclass(frozen=True)
class Row:
    """One comparison: ``measure`` of algorithm ``a`` against ``measure_b`` of ``b``."""

    label: str
    paper: str
    a: str
    measure: str
    b: str
    measure_b: str
    ratio: bool  # the paper states a ratio (a / b), not two levels

    def samples(self, summary: BatchSummary) -> tuple[np.ndarray, np.ndarray]:
        """The row's two samples over the batch's runs (each run that has the measure)."""
        return _values(summary, self.a, self.measure), _values(summary, self.b, self.measure_b)

    def ratio_of(self, summary: BatchSummary) -> float | None:
        """The ratio of the two samples' means (None where the row states none or b's is 0)."""
        a, b = self.samples(summary)
        return float(a.mean() / b.mean()) if self.ratio and len(a) and len(b) and b.mean() else None


ROWS = (
    Row(
        "degree of autonomy: TGI followers vs the conventionally controlled leader (whole trial)",
        "0.50 vs 0.26",
        "tgi",
        "autonomy_followers",
        "tgi",
        "autonomy_leader",
        False,
    ),
    Row(
        "degree of autonomy: TGI followers vs the leader over its approach alone",
        "",
        "tgi",
        "autonomy_followers",
        "tgi",
        "autonomy_leader_approach",
        False,
    ),
    Row(
        "stimulated share of the trial per follower: TGI / individual control",
        "about 0.5",
        "tgi",
        "stimulated_fraction_followers",
        "individual",
        "stimulated_fraction_followers",
        True,
    ),
    Row(
        "stimulated share of the trial: TGI followers / the conventionally controlled leader",
        "0.68 (0.50 / 0.74)",
        "tgi",
        "stimulated_fraction_followers",
        "tgi",
        "stimulated_fraction_leader",
        True,
    ),
    Row(
        "stimulated time per follower (s): TGI / individual control",
        "",
        "tgi",
        "stimulated_time_followers_s",
        "individual",
        "stimulated_time_followers_s",
        True,
    ),
    Row(
        "entanglements, markers under 6 cm for a second (Fig. 4d): TGI / BOIDS",
        "under 0.15 (over 85 % fewer)",
        "tgi",
        "entanglements",
        "boids",
        "entanglements",
        True,
    ),
    Row(
        "entanglements, bodies overlapping for a second (Fig. 4b): TGI / BOIDS",
        "under 0.15 (over 85 % fewer)",
        "tgi",
        "entanglements_overlapping",
        "boids",
        "entanglements_overlapping",
        True,
    ),
    Row(
        "share of the trial the closest pair is under 6 cm (Fig. 4e): TGI vs BOIDS",
        "TGI: mostly above 6 cm",
        "tgi",
        "closest_pair_close_share",
        "boids",
        "closest_pair_close_share",
        False,
    ),
)


def _values(summary: BatchSummary, algorithm: str, key: str) -> np.ndarray:
    runs = summary["algorithms"][algorithm]["runs"]
    return np.array([v for r in runs if (v := measure(r, key)) is not None], dtype=float)


def _level(v: np.ndarray) -> str:
    return f"{v.mean():.3g} +- {v.std():.2g}" if len(v) else "n/a"


def comparison_markdown(summary: BatchSummary) -> str:
    """The comparison table ('' unless the batch ran all three algorithms)."""
    if not set(ALGORITHMS) <= set(summary["algorithms"]):
        return ""
    lines = [
        "## The paper's comparison, predicted",
        "",
        "| comparison | paper | this batch | ratio | Mann-Whitney U p |",
        "|---|---|---|---:|---:|",
    ]
    for row in ROWS:
        a, b = row.samples(summary)
        ratio = "" if (r := row.ratio_of(summary)) is None else f"{r:.2f}"
        p = mannwhitneyu(a, b, alternative="two-sided").pvalue if len(a) and len(b) else np.nan
        lines.append(
            f"| {row.label} | {row.paper} | {_level(a)} vs {_level(b)} | {ratio} | {p:.2g} |"
        )
    tgi = summary["algorithms"]["tgi"]["mean"]
    trials = summary["trials"] * max(len(summary.get("arenas", [])), 1)  # each on each arena
    lines += [
        f"| TGI trials in which the swarm gathered in the goal area | 10 of 10 | "
        f"{tgi['gathered_fraction']:.0%} of {trials} | | |",
        "",
    ]
    return "\n".join(lines)
