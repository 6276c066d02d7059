"""sensitivity: Morris screening over the model space, stored as it goes and resumed."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from arena_sim.model_space import load_model_space
from cyborg_test_common.arena_factory import model
from swarm_experiment.provenance import TRIAL_MODULES, TRIAL_PACKAGES, trial_code_digest
from swarm_experiment.sensitivity import (
    SAMPLES,
    Design,
    SampleStore,
    analyse,
    design_of,
    holding,
    main,
    noise_floor,
    profile_outputs,
    reversals,
)

ROOT = Path(__file__).resolve().parents[3]

SHORT = ["--parameters", "respond_avoidance,neighbour_rest_gain,turn_noise", "--seeds", "1"]
SHORT += ["--trajectories", "2", "--duration", "3", "--jobs", "0", "--sobol", "2"]


def test_morris_ranks_a_function_whose_ranking_is_known():
    design = Design(["a", "b", "c", "d"], [[0.0, 1.0]] * 4, 20, 3, [1], "paper", 1.0)
    x = design.points()
    y = 8 * x[:, 0] + 4 * x[:, 1] ** 2 + 1 * x[:, 2] + 0 * x[:, 3] + x[:, 0] * x[:, 1]
    indices = analyse(design, x, {"y": y})["y"]
    assert sorted(indices, key=lambda p: -indices[p]["mu_star"]) == ["a", "b", "c", "d"]
    assert indices["d"]["mu_star"] == 0.0 and indices["c"]["sigma"] < 1e-9  # linear: no spread
    assert indices["b"]["sigma"] > 0.1  # the square and the product: effects that vary


def metrics(entanglements: float, overlapping: float, stimulated: float, gathered: bool) -> dict:
    return {
        "entanglements": entanglements,
        "entanglements_overlapping": overlapping,
        "autonomy_followers": 1 - stimulated,
        "stimulated_fraction_followers": stimulated,
        "time_to_gathered_s": 100.0 if gathered else None,
        "closest_pair_close_share": 0.25,
    }


def test_a_profiles_outputs_compare_its_algorithms_on_the_same_seeds():
    out = profile_outputs(
        {
            "tgi": [metrics(1, 0, 0.2, True), metrics(3, 0, 0.4, False)],
            "boids": [metrics(6, 0, 0.5, True), metrics(10, 0, 0.5, True)],
            "individual": [metrics(0, 0, 0.6, True), metrics(0, 0, 0.6, True)],
        }
    )
    assert out["entanglement_share_close"] == pytest.approx(2 / (2 + 8))
    assert out["entanglement_share_overlap"] == 0.5  # none either way: no difference
    assert out["autonomy_followers"] == pytest.approx(0.7)
    assert out["stimulated_ratio"] == pytest.approx(0.3 / 0.6)
    assert out["gathered_share"] == 0.5 and out["closest_close_share"] == 0.25


def test_a_screening_killed_and_resumed_gives_what_an_uninterrupted_one_gives(tmp_path):
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    main([*SHORT, "--out", str(whole)])
    main([*SHORT, "--out", str(parts), "--budget", "10"])  # stopped after 10 of 24 trials
    stopped = json.loads((parts / "morris.json").read_text())
    assert stopped["complete"] < 2
    assert stopped["under_way"]["profiles"] == 3  # 10 trials: three profiles of three algorithms
    assert "The trajectory under way: its steps so far" in (parts / "morris.md").read_text()
    with (parts / SAMPLES).open("a") as f:
        f.write('{"point": 23, "algorithm": "tg')  # the line a kill cut short
    main([*SHORT, "--out", str(parts)])  # resumed: the other 14 trials
    a, b = (json.loads((d / "morris.json").read_text()) for d in (whole, parts))
    assert a["complete"] == b["complete"] == 2
    assert a["indices"] == b["indices"] and set(a["indices"]) >= {"autonomy_followers"}
    # each screened output's two largest get Sobol indices on the surrogate of the 8 profiles
    assert a["sobol"] == b["sobol"] and set(a["sobol"]) == set(a["indices"])
    assert all(len(s["indices"]) == 2 and s["profiles"] == 8 for s in a["sobol"].values())
    page = (whole / "morris.md").read_text()
    assert "2 of 2 trajectories complete over 3 model parameters" in page
    assert "under way" not in page and a["under_way"]["profiles"] == 0
    assert (whole / "morris_autonomy_followers.png").stat().st_size > 1000
    assert (whole / "sobol_autonomy_followers.png").stat().st_size > 1000
    assert "Sobol indices of its 2 largest, on a quadratic surrogate of the 8 profiles" in page


def test_a_store_of_another_design_is_refused(tmp_path):
    design = Design(["a", "b"], [[0.0, 1.0]] * 2, 2, 1, [1], "paper", 1.0)
    SampleStore(tmp_path / SAMPLES, design)
    with pytest.raises(ValueError, match="another design"):
        SampleStore(tmp_path / SAMPLES, design._replace(trajectories=3))
    assert np.isfinite(design.points()).all()


def test_samples_of_other_trial_code_are_refused(tmp_path, monkeypatch):
    # a copy of the workspace's trial code and configuration, then one value of the model changed
    for part in ("config", *(f"src/{p}/{p}" for p in TRIAL_PACKAGES)):
        shutil.copytree(ROOT / part, tmp_path / "ws" / part)
    (tmp_path / "ws/src/swarm_experiment/swarm_experiment").mkdir(parents=True)
    for module in TRIAL_MODULES:
        name = f"src/swarm_experiment/swarm_experiment/{module}.py"
        shutil.copy(ROOT / name, tmp_path / "ws" / name)
    monkeypatch.setenv("CYBORG_WS", str(tmp_path / "ws"))
    made = design_of(load_model_space(model()), ["turn_noise", "turn_tau"], 2, 1, "paper", 1.0)
    assert made.simulator == trial_code_digest()
    SampleStore(tmp_path / SAMPLES, made)
    config = tmp_path / "ws/config/arena_sim.yaml"
    config.write_text(config.read_text().replace("turn_noise: 0.3 ", "turn_noise: 0.31"))
    changed = design_of(load_model_space(model()), ["turn_noise", "turn_tau"], 2, 1, "paper", 1.0)
    assert changed.simulator != made.simulator
    with pytest.raises(ValueError, match="trial code"):
        SampleStore(tmp_path / SAMPLES, changed)


def test_a_step_that_carries_an_output_across_its_finding_is_a_reversal():
    design = Design(["a", "b"], [[0.0, 1.0]] * 2, 2, 1, [1], "paper", 1.0)
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0], [1.0, 0.0]])
    share = np.array([0.1, 0.1, 0.4, 0.4, 0.4, 0.1])  # b up: 0.1 -> 0.4; a up: 0.4 -> 0.1
    found = reversals(design, points, {"entanglement_share_close": share})
    assert [(r.parameter, r.before, r.after, r.holds_after) for r in found] == [
        ("b", 0.0, 1.0, False),
        ("a", 0.0, 1.0, True),
    ]
    so_far = reversals(design, points[:3], {"entanglement_share_close": share[:3]})
    assert [r.parameter for r in so_far] == ["b"]  # a trajectory under way: its steps so far


def test_a_store_of_other_trial_code_is_taken_only_when_its_trials_rerun_as_stored(
    tmp_path, monkeypatch
):
    import swarm_experiment.sensitivity as sensitivity

    made = trial_code_digest()
    monkeypatch.setattr(sensitivity, "trial_code_digest", lambda: "0" * 16)  # other code
    main([*SHORT, "--out", str(tmp_path / "a"), "--budget", "8"])
    monkeypatch.setattr(sensitivity, "trial_code_digest", lambda: made)  # this code again
    with pytest.raises(SystemExit):  # refused without --rebase
        main([*SHORT, "--out", str(tmp_path / "a")])
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    main([*SHORT, "--out", str(tmp_path / "a"), "--rebase", "3"])  # checked, then resumed
    lines = (tmp_path / "a" / SAMPLES).read_text().splitlines()
    assert json.loads(lines[0])["design"]["simulator"] == made
    note = [json.loads(line)["rebased"] for line in lines if "rebased" in line]
    assert note[0]["from"] == "0" * 16 and note[0]["trials_checked"] == 3
    assert json.loads((tmp_path / "a" / "morris.json").read_text())["complete"] == 2
    # a stored trial that this code does not reproduce: the store is not taken
    samples = tmp_path / "b" / SAMPLES
    rows = samples.read_text().splitlines()
    first = json.loads(rows[1])
    first["metrics"]["entanglements"] += 1
    samples.write_text("\n".join([rows[0], json.dumps(first), *rows[2:]]) + "\n")
    with pytest.raises(ValueError, match="comes out otherwise"):
        sensitivity.rebase(
            samples, sensitivity.Design(**json.loads(lines[0])["design"]), 8, 0, None
        )
    assert json.loads(samples.read_text().splitlines()[0])["design"]["simulator"] == "0" * 16


def test_the_noise_floor_is_the_mu_star_the_seeds_spread_alone_gives(tmp_path):
    """Profiles whose TGI autonomy differs only by seed (sd 0.05 on one seed): the floor is what
    the mean of two seeds, differenced over a jump of 2/3, gives as a mean absolute value."""
    design = Design(["a", "b"], [[0.0, 1.0]] * 2, 2, 1, [1, 2], "paper", 1.0)
    store = SampleStore(tmp_path / SAMPLES, design)
    rng = np.random.default_rng(5)
    rows = range(600)  # more profiles than the design has: the floor reads only the records
    for row in rows:
        for seed in (1, 2):
            for algorithm in ("tgi", "boids", "individual"):
                m = metrics(5, 1, 0.3, True)
                m["autonomy_followers"] = 0.7 + rng.normal(0, 0.05)
                store.records[(row, algorithm, seed)] = m
    floor = noise_floor(design, store, rows)
    sd = math.sqrt(2 * 0.05**2 / 2) / (2 / 3)
    assert floor["autonomy_followers"] == pytest.approx(sd * math.sqrt(2 / math.pi), rel=0.1)
    assert floor["entanglement_share_close"] == 0.0  # the same on every seed
    one = noise_floor(design._replace(seeds=[1]), store, rows)
    assert all(math.isnan(v) for v in one.values())


def test_where_a_finding_holds_is_counted_over_the_profiles():
    spread = holding(
        {
            "entanglement_share_close": np.array([0.1, 0.2, 0.5]),  # holds under 0.13: once
            "autonomy_followers": np.array([0.4, np.nan, 0.6]),  # undefined once: not counted
        }
    )
    assert spread == {
        "entanglement_share_close": {
            "holds": 1.0, "profiles": 3.0, "lowest": 0.1, "median": 0.2, "highest": 0.5
        }
    }  # fmt: skip
