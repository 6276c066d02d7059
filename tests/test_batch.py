"""batch: one seed run both ways, on the headless engines and through the ROS graph; their metrics
agree within the stated tolerance. The graph differs only by transport (DDS delays and losses),
but that is enough for a trial's randomness to diverge: the graph gives a different draw each
run, and the headless run is one draw too. Measured over six graph runs of seed 1 for 60 s
(headless: followers' autonomy 0.825, stimulated time 10.5 s, 422 pulses): autonomy 0.81 to
0.87 (mean 0.84, sd 0.02), stimulated time 8.1 to 11.3 s (sd 1.2 s), pulses 337 to 458 (sd 44),
durations 60.1 to 60.4 s. The tolerances are about three standard deviations of the graph's
spread beyond that, so the check fails on wiring (a parameter, a rate, a lost topic), not on
chance: durations within 1 s (the world holds at t = 0 until the graph takes its mocap),
autonomy within 0.08, stimulated time and pulses within 45 %. The leader's autonomy is one
insect's (0.74 to 0.86 in those runs), so it is not a check of the wiring.
"""

from __future__ import annotations

import json
import os
import subprocess

import pytest

from graph_harness import ROOT
from swarm_experiment.batch import run_trial, summarise
from swarm_experiment.metrics import compute_metrics

pytestmark = pytest.mark.graph


@pytest.mark.timeout(300)
def test_one_seed_headless_and_through_the_graph_agree(tmp_path):
    headless = compute_metrics(run_trial("tgi", 1, "paper", 60.0))
    r = subprocess.run(
        [
            "bash",
            str(ROOT / "scripts/batch.sh"),
            "--trials",
            "1",
            "--algorithms",
            "tgi",
            "--duration",
            "60",
            "--graph",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=280,
        env=os.environ.copy(),
    )
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads((tmp_path / "summary.json").read_text())
    graph = summary["algorithms"]["tgi"]["runs"][0]
    assert summary["trials"] == 1 and graph["seed"] == headless["seed"] == 1
    assert graph["cyborgs"] == headless["cyborgs"] == 20
    assert abs(graph["duration_s"] - headless["duration_s"]) < 1.0
    assert abs(graph["autonomy_followers"] - headless["autonomy_followers"]) < 0.08
    for key in ("stimulated_time_followers_s", "pulses_total"):
        assert abs(graph[key] - headless[key]) <= 0.45 * headless[key], (
            key,
            graph[key],
            headless[key],
        )


def test_summary_has_mean_std_and_runs_per_algorithm():
    runs = [
        {"algorithm": "tgi", "seed": s, "entanglements": e, "leader_time_to_goal_s": g}
        for s, e, g in ((1, 2, 100.0), (2, 4, None))
    ]
    summary = summarise({"tgi": runs}, 2)
    tgi = summary["algorithms"]["tgi"]
    assert summary["trials"] == 2 and tgi["runs"] == runs
    assert tgi["mean"]["entanglements"] == 3 and tgi["std"]["entanglements"] == 1
    assert (
        tgi["mean"]["leader_time_to_goal_s"] == 100.0
        and tgi["mean"]["leader_reached_goal_fraction"] == 0.5
    )
