"""The conventional controller in closed loop through the engine, the tracker and the radio (the
headless graph, individual control): it gets round a rock wall wider than one escape and walks
over a hill, knowing nothing of either."""

from __future__ import annotations

import pytest

from swarm_experiment.graph import SimExperiment, sim_graph
from swarm_experiment.headless import HeadlessGraph
from swarm_experiment.metrics import compute_metrics

FIELD = """name: {name}
size: [3.5, 3.5]
start: {{center: [0.6, 1.75], size: [0.5, 0.6]}}
goal: {{center: [3.0, 1.75], radius: 0.4}}
ground: {{speed_scale: 0.85, turn_scale: 1.2}}
"""
# a 1.5 m wall across the direct line, 1.2 m from the start: an escape of 6 s (about 20 cm)
# does not get round it
WALL = "rocks:\n  - [[1.70, 1.00], [1.85, 1.00], [1.85, 2.50], [1.70, 2.50]]\n"
# a 12 cm sand hill on the direct line, flanks up to 15 degrees
HILL = "hills:\n  - {center: [1.8, 1.75], height: 0.12, sigma: 0.25}\n"


def time_to_goal(tmp_path, name: str, obstacle: str, seed: int, duration: float) -> float | None:
    field = tmp_path / f"{name}.yaml"
    field.write_text(FIELD.format(name=name) + obstacle)
    exp = SimExperiment("individual", cyborgs=2, seed=seed, arena=str(field), duration=duration)
    # stopped once both have arrived: the leader's time to the goal is known by then
    run = HeadlessGraph(sim_graph(exp), "individual", seed).run(duration)
    return compute_metrics(run)["leader_time_to_goal_s"]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_conventional_cyborg_gets_round_a_wide_rock_wall(tmp_path, seed):
    # measured: 113, 284, 206 s for seeds 1 to 3 (5 of 5 seeds within 290 s)
    reached = time_to_goal(tmp_path, "wall", WALL, seed, 360.0)
    assert reached is not None and reached < 360.0


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_conventional_cyborg_walks_over_a_hill_it_can_climb(tmp_path, seed):
    # measured: 63, 71, 89 s; the straight line from start to goal is about 2.4 m
    reached = time_to_goal(tmp_path, "hill", HILL, seed, 200.0)
    assert reached is not None and reached < 150.0
