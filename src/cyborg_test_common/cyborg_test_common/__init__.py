"""Test-only helpers shared by the packages' tests, as rosbag2's ``rosbag2_test_common``: the
graph harness and its probe (:mod:`.graph_harness`), the pytest plugin every test run loads
(:mod:`.plugin`, from pytest.ini), builders of swarms, arenas and rounds, reference rules the
cores are checked against, and the fixtures (``FIXTURES``: processes and rosbag2's own bags)."""

from pathlib import Path

__all__ = ["FIXTURES", "ROOT"]

FIXTURES = Path(__file__).resolve().parent / "fixtures"
ROOT = Path(__file__).resolve().parents[3]  # the repository: src/cyborg_test_common/<here>
