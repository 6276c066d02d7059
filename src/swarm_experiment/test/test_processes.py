"""ProcessGraph's stop when the operator interrupts it again: no node is left running on its own.
Real processes and real signals, sent to the launcher as a terminal's Ctrl-C is."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from cyborg_test_common import FIXTURES
from cyborg_test_common.graph_harness import wait_until

SLOW_GRAPH = FIXTURES / "slow_graph.py"
CHILDREN = 3


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.fixture
def slow_graph(tmp_path: Path) -> Iterator:
    """Start the fixture's graph with children taking ``delay`` s to exit; every child killed at
    the end whatever the test found."""
    started: list[subprocess.Popen] = []

    def start(delay: float, interrupts_ignored: bool = False) -> subprocess.Popen:
        """The launcher; with ``interrupts_ignored`` started with SIGINT ignored, as a
        non-interactive shell starts a job run with ``&``."""
        argv = [sys.executable, str(SLOW_GRAPH), str(tmp_path), str(CHILDREN), str(delay)]
        if interrupts_ignored:
            argv = ["bash", "-c", 'trap "" INT; exec "$@"', "bash", *argv]
        with (tmp_path / "stderr").open("w") as stderr:  # the child keeps its own descriptor
            launcher = subprocess.Popen(
                argv,
                stdout=subprocess.PIPE,
                stderr=stderr,
                text=True,
                start_new_session=True,
            )
        started.append(launcher)
        assert launcher.stdout.readline().strip() == "up"
        return launcher

    yield start
    for launcher in started:
        launcher.kill()
        launcher.communicate()
    for pid in pids(tmp_path):
        if alive(pid):
            os.kill(pid, signal.SIGKILL)


def pids(out: Path) -> list[int]:
    return [int(p.stem) for p in out.glob("*.pid")]


def files(out: Path, suffix: str) -> set[int]:
    return {int(p.stem) for p in out.glob(f"*.{suffix}")}


def test_a_second_interrupt_while_stopping_lets_every_node_stop_cleanly(slow_graph, tmp_path):
    launcher = slow_graph(1.0)
    launcher.send_signal(signal.SIGINT)
    wait_until(lambda: files(tmp_path, "stopping"), 30, "the first child stopping")
    launcher.send_signal(signal.SIGINT)  # impatient: before, this left two children running
    assert launcher.wait(timeout=60) == 130
    err = (tmp_path / "stderr").read_text()
    assert not any(alive(pid) for pid in pids(tmp_path)), err
    assert files(tmp_path, "clean") == set(pids(tmp_path)), err  # each exited on its own
    assert "stopping 3 more process(es)" in err, err


def test_a_third_interrupt_kills_what_is_left_at_once(slow_graph, tmp_path):
    launcher = slow_graph(60.0)  # each child would take the whole 10 s grace
    launcher.send_signal(signal.SIGINT)
    wait_until(lambda: files(tmp_path, "stopping"), 30, "the first child stopping")
    launcher.send_signal(signal.SIGINT)
    stderr = tmp_path / "stderr"
    wait_until(lambda: "stopping 3 more" in stderr.read_text(), 30, "the stop saying what is left")
    launcher.send_signal(signal.SIGINT)
    wait_until(lambda: not any(alive(pid) for pid in pids(tmp_path)), 5, "every child gone at once")
    assert launcher.wait(timeout=30) == 130
    err = stderr.read_text()
    assert "killed: child0, child1, child2" in err, err
    assert not files(tmp_path, "clean")


def test_a_launcher_started_with_interrupts_ignored_still_stops_its_nodes_on_one(
    slow_graph, tmp_path
):
    launcher = slow_graph(0.2, interrupts_ignored=True)  # as `sim_run.sh &` from a script
    launcher.send_signal(signal.SIGINT)
    assert launcher.wait(timeout=60) == 130
    err = (tmp_path / "stderr").read_text()
    assert not any(alive(pid) for pid in pids(tmp_path)), err
    assert files(tmp_path, "clean") == set(pids(tmp_path)), err  # the nodes got SIGINT too
