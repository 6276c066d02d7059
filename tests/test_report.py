"""swarm_experiment.report: what a report takes from the bag alone."""

from __future__ import annotations

from types import SimpleNamespace

from arena_sim.arena import load_arena
from swarm_experiment.report import recorded_arena


def bag_saying(**custom_data: str) -> SimpleNamespace:
    return SimpleNamespace(custom_data=custom_data)


def test_the_runs_arena_is_drawn_when_this_machine_has_it(capsys):
    arena = recorded_arena(bag_saying(arena="random:4"))
    assert arena is not None and arena.rocks == load_arena("random:4").rocks
    assert recorded_arena(bag_saying(algorithm="tgi")) is None  # a real run names none
    assert recorded_arena(bag_saying(arena="/elsewhere/lab_field.yaml")) is None
    assert "the run's arena is not drawn" in capsys.readouterr().err
