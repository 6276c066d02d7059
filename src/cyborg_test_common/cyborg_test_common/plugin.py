"""The pytest plugin of every package's tests (pytest.ini loads it with ``-p``, so ``pytest``
and ``colcon test`` alike): isolation first, this test run gets its own ROS domain,
localhost-only discovery and its own log directory before anything imports rclpy; then the
``graph`` and ``probe`` fixtures and the order and timeout of the tests marked ``long``.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from . import ROOT


def _test_domain() -> int:
    """One domain per test process (valid Fast DDS domains are 0..232): pytest-xdist's workers of
    one run (gw0, gw1, ...) take consecutive domains from one base, their controller's pid."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if worker is None:
        return 100 + os.getpid() % 100
    return 100 + (os.getppid() + int(worker.removeprefix("gw"))) % 100


# children inherit the environment
os.environ["ROS_DOMAIN_ID"] = os.environ.get("CYBORG_TEST_DOMAIN_ID", str(_test_domain()))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; the range above replaces it
os.environ.setdefault("ROS_LOG_DIR", tempfile.mkdtemp(prefix="cyborg_ros_logs_"))
os.environ["CYBORG_CONFIG_DIR"] = str(ROOT / "config")

import pytest  # noqa: E402

from .graph_harness import Graph, Probe  # noqa: E402


@pytest.fixture
def graph(tmp_path: Path, request: pytest.FixtureRequest):
    g = Graph(tmp_path)
    yield g
    g.stop_all()
    report = getattr(request.node, "rep_call", None)
    if report is not None and report.failed:
        print(g.logs())


@pytest.fixture
def probe():
    p = Probe()
    yield p
    p.close()


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    report = yield
    if report.when == "call":
        item.rep_call = report
    return report


LONG_TIMEOUT_S = 300
"""A long test's timeout, unless it sets its own: a minute's work took over two on a machine
whose two cores a batch shared (pytest.ini's 120 s is for the rest)."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The tests marked ``long`` first, the rest in their order: each long one then starts while
    there are short ones left to share out, and the test processes finish together."""
    items.sort(key=lambda item: item.get_closest_marker("long") is None)
    for item in items:
        if item.get_closest_marker("long") and not item.get_closest_marker("timeout"):
            item.add_marker(pytest.mark.timeout(LONG_TIMEOUT_S))
