"""calibrate: the choice rule, the write into config/, and a smoke run of the search."""

from __future__ import annotations

import json
import shutil

import pytest

from cyborg_test_common.graph_harness import ROOT
from swarm_experiment.calibrate import apply, choose, main


def row(theta, v, mean, reached=1.0):
    return {"theta": theta, "v": v, "mean": mean, "sd": 0.1, "leader_reached_fraction": reached}


def test_the_nearest_pair_whose_leader_arrives_is_chosen():
    rows = [row(0.8, 0.04, 0.33), row(1.2, 0.045, 0.25, reached=0.8), row(1.2, 0.05, 0.14)]
    assert choose(rows) is rows[0]  # 0.25 is nearer, but that leader arrived in 80 % only
    assert choose([row(1.0, 0.05, 0.2, reached=0.5)]) is None


def test_apply_sets_the_two_thresholds_and_keeps_the_rest(tmp_path, monkeypatch):
    config = tmp_path / "config"
    shutil.copytree(ROOT / "config", config)
    monkeypatch.setenv("CYBORG_CONFIG_DIR", str(config))
    before = (config / "stim_tracker.yaml").read_text()
    path = apply(row(0.9, 0.0475, 0.26))
    after = path.read_text()
    assert "theta_threshold: 0.9 " in after and "v_threshold: 0.0475 " in after
    changed = [a for a, b in zip(before.splitlines(), after.splitlines(), strict=True) if a != b]
    assert len(changed) == 2 and len(before.splitlines()) == len(after.splitlines())


@pytest.mark.long
def test_a_small_search_writes_its_table_figure_and_choice_and_leaves_config_alone(
    tmp_path, capsys
):
    out = tmp_path / "cal"
    config = (ROOT / "config" / "stim_tracker.yaml").read_text()
    code = main(
        [
            "--seeds",
            "1",
            "--theta",
            "1.2",
            "--v",
            "0.0425,0.05",
            "--duration",
            "150",
            "--jobs",
            "0",
            "--out",
            str(out),
        ]
    )
    summary = json.loads((out / "calibration.json").read_text())
    assert code == 0 and len(summary["grid"]) == 2 and summary["seeds"] == 1
    assert summary["chosen"]["tracker.theta_threshold"] == 1.2
    assert all(len(r["runs"]) == 1 for r in summary["grid"])
    assert "**chosen**" in (out / "calibration.md").read_text()
    assert (out / "calibration.png").stat().st_size > 10_000
    assert "calibrate: config/stim_tracker.yaml holds" in capsys.readouterr().out
    assert (ROOT / "config" / "stim_tracker.yaml").read_text() == config  # without --apply
