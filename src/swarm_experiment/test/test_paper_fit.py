"""The declared calibration's search recovers known values from a simulated "paper" (a toy model
with a known answer), resumes from its store, and names a bad declaration."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from arena_sim.model_profile import load_profile
from arena_sim.model_space import Dimension
from cyborg_common.config import config_dir
from swarm_experiment.paper_fit import (
    Bound,
    Target,
    accepted,
    chosen_bounds,
    discrepancy,
    held_out,
    load_targets,
    main,
    search,
)

ROOT = Path(__file__).resolve().parents[3]

BOUNDS = [Bound("a", 0.0, 1.0), Bound("b", 0.0, 1.0), Bound("c", 0.0, 1.0)]
TRUTH = {"a": 0.3, "b": 0.7, "c": 0.2}


def toy(values: dict[str, float]) -> dict[str, float]:
    """Figures of a model whose parameters each figure pins in turn (one answer)."""
    a, b, c = values["a"], values["b"], values["c"]
    return {"f1": a, "f2": a + b, "f3": b * c}


def paper() -> list[Target]:
    """The toy model's own figures at TRUTH as the targets, each within a tenth of its range."""
    return [Target(name, value, 0.05) for name, value in toy(TRUTH).items()]


def test_the_search_recovers_known_values_from_a_simulated_paper(tmp_path):
    found = search(toy, BOUNDS, paper(), 80, tmp_path / "fit.journal")
    assert found.accepted and found.evaluations == 80
    for name, value in TRUTH.items():
        assert found.values[name] == pytest.approx(value, abs=0.1), found


def test_a_killed_search_goes_on_from_its_stored_evaluations(tmp_path):
    store = tmp_path / "fit.journal"
    calls = []

    def counted(values):
        calls.append(values)
        return toy(values)

    first = search(counted, BOUNDS, paper(), 10, store)  # stopped after 10
    assert first.evaluations == 10 and len(calls) == 10
    resumed = search(counted, BOUNDS, paper(), 25, store)
    assert resumed.evaluations == 25 and len(calls) == 25  # only the 15 it lacked ran
    assert resumed.discrepancy <= first.discrepancy


def test_a_store_of_another_simulator_is_refused(tmp_path):
    store = tmp_path / "fit.journal"
    search(toy, BOUNDS, paper(), 3, store, simulator="code a")
    assert search(toy, BOUNDS, paper(), 4, store, simulator="code a").evaluations == 4
    with pytest.raises(ValueError, match="other trial code"):
        search(toy, BOUNDS, paper(), 5, store, simulator="code b")


def test_an_evaluation_that_fails_is_stored_as_failed_and_the_search_goes_on(tmp_path):
    def flaky(values):
        if values["a"] > 0.8:
            raise RuntimeError("a batch lost its workers")
        return toy(values)

    found = search(flaky, BOUNDS, paper(), 15, tmp_path / "fit.journal")
    assert found.evaluations == 15
    with pytest.raises(RuntimeError, match="failed"):  # all failing: it ends, it does not spin
        search(lambda values: {"f1": 1 / 0}, BOUNDS, paper(), 3, tmp_path / "never.journal")


def test_the_discrepancy_and_acceptance_are_the_declared_ones():
    targets = [Target("x", 1.0, 0.5), Target("y", 0.0, 0.1)]
    assert discrepancy({"x": 2.0, "y": 0.1}, targets) == pytest.approx(4.0 + 1.0)
    assert discrepancy({"x": 1.0}, targets) == float("inf")  # a missing figure
    assert accepted({"x": 1.5, "y": -0.1}, targets)
    assert not accepted({"x": 1.6, "y": 0.0}, targets)


def test_the_committed_declaration_has_targets_the_search_can_aim_at():
    declared = yaml.safe_load((config_dir() / "fit_paper.yaml").read_text())
    targets = load_targets(declared)
    assert {t.name for t in targets} == {"autonomy_followers"}
    assert all(t.tolerance > 0 for t in targets)
    with pytest.raises(ValueError, match="tolerance"):
        load_targets(
            {"targets": [{"metric": "m", "algorithm": "tgi", "value": 1.0, "tolerance": 0.0}]}
        )
    with pytest.raises(ValueError, match="algorithm"):
        load_targets({"targets": [{"metric": "m", "value": 1.0, "tolerance": 0.1}]})


SPACE = {
    "a": Dimension("a", "assumption", "", 0.0, 1.0),
    "b": Dimension("b", "assumption", "", 0.0, 2.0),
    "c": Dimension("c", "source", "", 0.0, 1.0),
    "d": Dimension("d", "assumption", "", 5.0, 6.0),
}


def test_the_declared_rule_moves_each_screened_targets_largest_assumptions():
    ranking = {
        "y": {"a": {"mu_star": 0.1}, "b": {"mu_star": 0.3}, "c": {"mu_star": 0.9}},
        "z": {"d": {"mu_star": 0.2}, "b": {"mu_star": 0.5}},
    }
    rule = {"rule": "top_mu_star", "per_target": 1, "kinds": ["assumption"]}
    targets = [Target("y", 0.0, 1.0), Target("z", 0.0, 1.0), Target("unscreened", 0.0, 1.0)]
    # c ranks first for y but is sourced; b is top of both and moves once
    assert chosen_bounds(rule, ranking, SPACE, targets) == [Bound("b", 0.0, 2.0)]
    two = chosen_bounds({**rule, "per_target": 2}, ranking, SPACE, targets)
    assert [b.name for b in two] == ["b", "a", "d"]
    with pytest.raises(ValueError, match="screening"):
        chosen_bounds(rule, ranking, SPACE, [Target("unscreened", 0.0, 1.0)])
    with pytest.raises(ValueError, match="rule"):
        chosen_bounds({**rule, "rule": "all"}, ranking, SPACE, targets)


def test_each_held_out_finding_is_read_from_a_batch_as_its_comparison_states_it():
    summary = json.loads((ROOT / "docs/comparison/summary.json").read_text())
    declared = yaml.safe_load((config_dir() / "fit_paper.yaml").read_text())
    checked = {c["what"]: c for c in held_out(declared, summary)}
    algorithms = summary["algorithms"]

    def mean(algorithm, key):
        return float(np.mean([r[key] for r in algorithms[algorithm]["runs"]]))

    close = checked["entanglements TGI / BOIDS, markers under 6 cm (Fig. 4a, 4d)"]
    assert close["value"] == pytest.approx(
        mean("tgi", "entanglements") / mean("boids", "entanglements")
    )
    assert close["holds"] is (close["value"] < 0.15)
    gathered = checked["the swarm gathered in the goal area (10 of 10 trials)"]
    assert gathered["value"] == algorithms["tgi"]["mean"]["gathered_fraction"]
    assert gathered["holds"] is (gathered["value"] >= 1.0)
    # the arenas' finding names whole results, not a figure of this batch: not checked here
    assert len(checked) == len([e for e in declared["held_out"] if "holds" in e]) == 5


def short_declaration(tmp_path: Path, tolerance: float) -> Path:
    """The committed declaration (its screening found in the workspace) on short trials of one
    seed, its profile written under tmp."""
    declared = yaml.safe_load((config_dir() / "fit_paper.yaml").read_text())
    declared["targets"][0]["tolerance"] = tolerance
    declared["method"].update(seeds=[1], duration=4.0)
    declared["profile"] = str(tmp_path / "arena_sim_fitted.yaml")
    path = tmp_path / "fit_paper.yaml"
    path.write_text(yaml.safe_dump(declared))
    return path


def fit(declaration: Path, out: Path, evaluations: int, *extra: str) -> int:
    """paper_fit's exit code, on short trials in this process."""
    argv = ["--declaration", str(declaration), "--jobs", "0", "--out", str(out), *extra]
    return main([*argv, "--evaluations", str(evaluations)])


def test_the_fit_runs_batches_resumes_and_writes_an_accepted_profile(tmp_path):
    declaration = short_declaration(tmp_path, tolerance=1.0)  # any autonomy is accepted
    assert fit(declaration, tmp_path / "fit", 2) == 0
    assert fit(declaration, tmp_path / "fit", 3) == 0  # one more, from the stored two
    found = json.loads((tmp_path / "fit/fit.json").read_text())
    assert len(found["evaluations"]) == 3
    assert [b["name"] for b in found["bounds"]] == [
        "avoid_slowdown",
        "habituation_half",
        "response_probability",
        "walk_bout_mean",
        "rest_bout_mean",
    ]
    profile = load_profile(str(tmp_path / "arena_sim_fitted.yaml"))
    assert profile == {f"model.{k}": v for k, v in found["best"]["values"].items()}
    assert (tmp_path / "fit/corner.png").stat().st_size
    assert "Accepted: the best evaluation is the profile" in (tmp_path / "fit/fit.md").read_text()


def test_a_fit_not_accepted_writes_no_profile_and_says_so(tmp_path):
    declaration = short_declaration(tmp_path, tolerance=1e-9)
    out = tmp_path / "fit"
    assert fit(declaration, out, 1) == 0
    assert not (tmp_path / "arena_sim_fitted.yaml").exists()  # the outcome is on the page
    assert "no profile was written" in (out / "fit.md").read_text()
    assert json.loads((out / "fit.json").read_text())["best"]["accepted"] is False


def test_the_simulated_paper_aims_at_its_known_profiles_own_figures(tmp_path):
    declaration = short_declaration(tmp_path, tolerance=1.0)
    out = tmp_path / "simulated"
    assert fit(declaration, out, 1, "--simulated") == 0
    kept = json.loads((out / "simulated_paper.json").read_text())
    found = json.loads((out / "fit.json").read_text())
    assert kept["values"]["avoid_slowdown"] == pytest.approx(0.2 + 0.3 * (1.0 - 0.2))
    assert found["targets"][0]["value"] == kept["figures"]["autonomy_followers"]
    assert not (tmp_path / "arena_sim_fitted.yaml").exists()  # a check writes no profile
