"""comparison: the paper's comparison table from a batch summary."""

from __future__ import annotations

import pytest

from swarm_experiment.comparison import comparison_markdown, finding_holds


def summary(values: dict[str, dict[str, list[float]]], gathered: float = 1.0) -> dict:
    """A batch summary whose algorithms' runs carry ``values[algorithm][measure]``."""
    algorithms = {}
    for algorithm, measures in values.items():
        n = len(next(iter(measures.values())))
        runs = [{m: v[k] for m, v in measures.items()} for k in range(n)]
        algorithms[algorithm] = {"runs": runs, "mean": {"gathered_fraction": gathered}}
    return {"trials": 10, "algorithms": algorithms}


def rows(markdown: str) -> dict[str, list[str]]:
    out = {}
    for line in markdown.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 5 and cells[0] not in ("comparison", "---"):
            out[cells[0]] = cells[1:]
    return out


TEN = [float(k) for k in range(10)]


def batch(gathered: float = 1.0) -> dict:
    tgi = {
        "autonomy_followers": [0.5 + 0.01 * k for k in range(10)],
        "autonomy_leader": [0.2 + 0.002 * k for k in range(10)],  # every one below the followers'
        "autonomy_leader_approach": [0.5 + 0.01 * k for k in range(10)],  # the same sample
        "stimulated_time_followers_s": [50.0 + k for k in TEN],
        "entanglements": [1.0 + k for k in TEN],
        "entanglements_overlapping": [k for k in TEN],
        "closest_pair_close_share": [0.1] * 10,
    }
    individual = {**tgi, "stimulated_time_followers_s": [100.0 + 2 * k for k in TEN]}
    boids = {
        **tgi,
        "entanglements": [20.0 + 2 * k for k in TEN],
        "entanglements_overlapping": [10.0 + k for k in TEN],
        "closest_pair_close_share": [0.6] * 10,
    }
    return summary({"tgi": tgi, "boids": boids, "individual": individual}, gathered)


def test_each_comparison_gives_both_levels_the_ratio_and_the_p_value():
    table = rows(comparison_markdown(batch()))
    whole = table[
        "degree of autonomy: TGI followers vs the conventionally controlled leader (whole trial)"
    ]
    assert whole[0] == "0.50 vs 0.26"
    assert whole[1].startswith("0.545 +- ") and " vs 0.209 +- " in whole[1]
    assert whole[2] == "" and float(whole[3]) < 0.001  # 10 of 10 apart: p = 0.00018
    approach = table["degree of autonomy: TGI followers vs the leader over its approach alone"]
    assert float(approach[3]) == 1.0  # the same sample
    stimulated = table["stimulated time per follower (s): TGI / individual control"]
    assert stimulated[2] == "0.50"  # 54.5 / 109
    entangled = table["entanglements, markers under 6 cm for a second (Fig. 4d): TGI / BOIDS"]
    assert entangled[2] == "0.19" and float(entangled[3]) < 0.001  # 5.5 / 29
    overlapping = table["entanglements, bodies overlapping for a second (Fig. 4b): TGI / BOIDS"]
    assert overlapping[2] == "0.31"  # 4.5 / 14.5
    close = table["share of the trial the closest pair is under 6 cm (Fig. 4e): TGI vs BOIDS"]
    assert close[1].startswith("0.1 +- 0 vs 0.6 +- ") and close[2] == ""


def test_the_gathered_trials_are_counted_and_a_partial_batch_has_no_table():
    table = rows(comparison_markdown(batch(gathered=0.7)))
    assert table["TGI trials in which the swarm gathered in the goal area"][1] == "70% of 10"
    two_arenas = rows(comparison_markdown({**batch(gathered=0.7), "arenas": ["a", "b"]}))
    assert two_arenas["TGI trials in which the swarm gathered in the goal area"][1] == "70% of 20"
    partial = batch()
    del partial["algorithms"]["boids"]
    assert comparison_markdown(partial) == ""


def test_a_findings_condition_is_judged_one_way_for_the_screening_and_the_fit():
    assert finding_holds(("<", 0.15), 0.14) and not finding_holds(("<", 0.15), 0.15)
    assert finding_holds((">=", 1.0), 1.0) and not finding_holds((">=", 1.0), 0.9)
    assert finding_holds(("between", 0.35, 0.65), 0.65)
    assert not finding_holds(("between", 0.35, 0.65), 0.3)
    with pytest.raises(ValueError, match="unknown finding condition"):
        finding_holds(("~", 1.0), 1.0)
