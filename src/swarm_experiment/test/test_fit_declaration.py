"""config/fit_paper.yaml, the calibration declared before any fit runs (#38 item 4), names only
what exists: comparison rows, metrics, results and model-space kinds."""

from __future__ import annotations

import yaml

from arena_sim.model_space import KINDS
from cyborg_common.config import config_dir
from swarm_experiment.comparison import ROWS
from swarm_experiment.metrics import MEASURES
from swarm_experiment.results import RESULTS
from swarm_experiment.summary import EVENT_SHARES

DECLARED = yaml.safe_load((config_dir() / "fit_paper.yaml").read_text())


def test_the_declaration_names_only_rows_metrics_and_results_that_exist():
    labels = {row.label for row in ROWS}
    names = {r.name for r in RESULTS}
    metrics = set(MEASURES) | set(EVENT_SHARES.values())
    for entry in DECLARED["targets"] + DECLARED["held_out"]:
        assert {"what"} <= set(entry) and ("finding" in entry) != ("value" in entry)
        if "comparison_row" in entry:
            assert entry["comparison_row"] in labels
        if "metric" in entry:
            assert entry["metric"] in metrics and entry["algorithm"] in ("tgi", "boids")
        assert set(entry.get("results", [])) <= names
    assert set(DECLARED["parameters"]["kinds"]) <= set(KINDS) - {"fixed"}
    targets = {e["metric"] for e in DECLARED["targets"]}
    held_out = {e.get("metric") or e.get("comparison_row") for e in DECLARED["held_out"]}
    assert targets.isdisjoint(held_out)  # nothing is both fitted and held out
