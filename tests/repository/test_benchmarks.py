"""Every benchmark runs in a smoke size, so none can rot: each prints its figures as JSON on its
last line, and they are figures (positive, finite), not placeholders.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import pytest

from cyborg_test_common.graph_harness import ROOT

BENCH = ROOT / "benchmarks"


def run(argv: list[str], timeout: float = 200) -> dict:
    r = subprocess.run(
        argv, capture_output=True, text=True, timeout=timeout, env=os.environ.copy(), cwd=ROOT
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def positive_numbers(tree) -> list[float]:
    if isinstance(tree, dict):
        return [x for v in tree.values() for x in positive_numbers(v)]
    return [tree] if isinstance(tree, (int, float)) else []


def test_bench_sim_through_its_script():
    result = run(
        ["bash", str(ROOT / "scripts/bench_sim.sh"), "--sizes", "20,100", "--seconds", "2"]
    )
    assert set(result["rtf"]) == {"20", "100"}
    assert all(math.isfinite(v) and v > 1 for v in result["rtf"].values())  # faster than real time


def test_bench_headless():
    result = run(
        [
            sys.executable,
            str(BENCH / "bench_headless.py"),
            "--algorithms",
            "tgi,individual",
            "--duration",
            "5",
        ]
    )
    assert result["duration_s"] == 5 and set(result["wall_s"]) == {"tgi", "individual"}
    assert all(0 < v < 60 for v in result["wall_s"].values())
    profile = result["tgi_profile"]  # what bounds it: each core's share, and the rest
    assert {"arena_sim: insects and physics", "planners", "mocap_bridge: poses in"} <= set(profile)
    assert sum(profile.values()) == pytest.approx(1.0, abs=0.01) and min(profile.values()) >= 0


def test_bench_batch():
    result = run(
        [sys.executable, str(BENCH / "bench_batch.py"), "--trials", "1", "--duration", "3",
         "--comparison-trials", "1"]
    )  # fmt: skip
    batch = result["batch"]
    assert batch["trials"] == 1 and batch["simulated_s"] == pytest.approx(3.0, abs=0.1)
    # each figure is rounded as printed (the simulated seconds to 0.1 s): within a few per cent
    rtf = batch["simulated_s"] / batch["wall_s"]
    assert batch["real_time_factor"] == pytest.approx(rtf, rel=0.05)
    assert sum(batch["share"].values()) == pytest.approx(1.0, abs=0.01)
    assert result["comparison"]["trials"] == 3 and result["comparison"]["wall_s"] > 0


def test_bench_estimator():
    result = run(
        [sys.executable, str(BENCH / "bench_estimator.py"), "--bodies", "20", "--frames", "200"]
    )
    ways = result["us_per_frame"]["20"]
    assert set(ways) == {"frame", "frame_and_state", "block", "snapshot"}
    assert all(math.isfinite(v) and v > 0 for v in ways.values())


def test_bench_msg_layout():
    result = run(
        [sys.executable, str(BENCH / "bench_msg_layout.py"), "--sizes", "20", "--repeat", "20"]
    )
    assert result and all(math.isfinite(v) and v > 0 for v in positive_numbers(result))


@pytest.mark.graph
def test_bench_planner_hosting():
    result = run(
        [
            sys.executable,
            str(BENCH / "bench_planner_hosting.py"),
            "--followers",
            "3",
            "--seconds",
            "2",
        ]
    )
    hosting = result["planner_hosting"]
    assert set(hosting) == {"processes", "one_process"}
    assert hosting["processes"]["processes"] >= 3 and hosting["one_process"]["plans_per_s"] > 0


@pytest.mark.graph
@pytest.mark.parametrize(
    "layout", [["frame"], ["poses"], ["poses", "--out-of-phase"]], ids=" ".join
)
def test_bench_control_latency(layout):
    result = run(
        [
            sys.executable,
            str(BENCH / "bench_control_latency.py"),
            "--sizes",
            "6",
            "--seconds",
            "3",
            "--layout",
            *layout,
        ]
    )
    assert result["layout"] == layout[0] and result["out_of_phase"] == (len(layout) > 1)
    r = result["control_latency"]["6"]
    assert r["samples"] > 5 and 0 < r["p50_ms"] <= r["p95_ms"] <= r["p99_ms"] < 1000
    # a cyborg's own pose is never newer than the state's newest
    assert r["p50_ms"] <= r["pose_p50_ms"] <= r["pose_p99_ms"] < 1000
    assert set(r["hops_p50_ms"]) == {"bridge", "planner", "tracker", "radio"}
    assert r["mocap_frames_per_s"] > 50


@pytest.mark.graph
def test_bench_graph_scale():
    result = run(
        [sys.executable, str(BENCH / "bench_graph_scale.py"), "--sizes", "6", "--seconds", "3"]
    )
    r = result["graph_scale"]["6"]
    assert r["real_time_factor"] > 0.5 and r["mocap_frames_published"] > 300
    assert 0 < r["recorder_kept"] <= 1 and 0 < r["bridge_took"] <= 1
    assert set(r["cores"]) == set(r["rss_mb"]) and len(r["cores"]) == 7
    assert all(v > 0 for v in r["rss_mb"].values())


def test_proc_stats_reads_cpu_memory_and_children_of_real_processes():
    from cyborg_test_common.proc_stats import cpu_seconds, proc_tree, rss_mb

    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        me = os.getpid()
        assert child.pid in proc_tree(me) and proc_tree(me)[0] == me
        before = cpu_seconds([me])
        sum(i * i for i in range(3_000_000))  # some CPU time of our own
        assert cpu_seconds([me]) > before >= 0
        assert 10 < rss_mb([me]) < rss_mb([me, child.pid]) < 10_000
    finally:
        child.kill()
        child.wait()


def test_the_benchmark_table_is_what_the_kept_figures_give():
    r = subprocess.run(
        [sys.executable, str(BENCH / "record.py"), "--check"], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stdout + r.stderr
    kept = sorted(p.stem for p in (ROOT / "docs" / "benchmarks").glob("*.json"))
    assert kept, "no benchmark figures kept in docs/benchmarks/"
    for name in kept:
        record = json.loads((ROOT / "docs" / "benchmarks" / f"{name}.json").read_text())
        assert {"command", "commit", "date", "machine", "figures"} <= set(record), name
        assert positive_numbers(record["figures"]), name


def test_bench_fit_recovery():
    argv = [sys.executable, str(BENCH / "bench_fit_recovery.py"), "--protocol-seconds", "120"]
    result = run([*argv, "--insects", "6", "--trials", "1", "--duration", "30"])
    assert set(result) == {"protocol", "swarm"}
    probability = result["protocol"]["response_probability"]
    assert probability["true"] == 0.6 and probability["events"] > 20  # 6 insects, 10 pulses each
    assert all(v["fitted"] is None or math.isfinite(v["fitted"]) for v in result["swarm"].values())
