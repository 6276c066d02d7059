"""A planning round held to the per-follower rule it replaced: both plan every state, and every
plan that differs is kept (``src/tgi_planner/test/test_tgi_round.py``, ``test_boids_round.py``)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any, Protocol

from cyborg_common.swarm_state import SwarmArrays
from swarm_experiment.graph import ARENA_SIM, SimExperiment, sim_graph
from swarm_experiment.headless import HeadlessGraph
from tgi_planner.plan import Plan

LEADER_LOSS = "cyborg00@8+4"  # s: the leader's marker lost at 8 s for 4 s


class OnePlanner(Protocol):
    """A per-follower rule: one follower's plan on a state."""

    def plan(self, state: SwarmArrays) -> Plan:
        """The follower's plan on ``state``."""


class BothRules:
    """The round ``round_`` (anything with ``plan(state) -> list[Plan]``), with ``reference``
    (one per-follower planner for each of its followers, in order) planning beside it on every
    state it is given."""

    def __init__(self, round_: Any, reference: Sequence[OnePlanner]):
        self.round = round_
        self.reference = list(reference)
        self.plans: list[Plan] = []
        self.differences: list[tuple[float, Plan, Plan]] = []

    def plan(self, state: SwarmArrays) -> list[Plan]:
        """The round's plans on ``state``; the reference's that differ are kept."""
        plans = self.round.plan(state)
        expected = [follower.plan(state) for follower in self.reference]
        self.plans += plans
        self.differences += [
            (state.stamp, a, b) for a, b in zip(expected, plans, strict=True) if a != b
        ]
        return plans


def trial_beside(
    algorithm: str, seed: int, duration: float, reference: Callable[[Any], Sequence[OnePlanner]]
) -> BothRules:
    """A headless trial of ``algorithm`` (the leader's marker lost for a while) whose followers'
    round plans with ``reference(round)`` beside it; what both planned."""
    exp = SimExperiment(algorithm=algorithm, seed=seed, duration=duration)
    nodes = [
        replace(n, parameters={**n.parameters, "mocap.scripted_occlusions": LEADER_LOSS})
        if n.name == ARENA_SIM
        else n
        for n in sim_graph(exp)
    ]
    run = HeadlessGraph(nodes, algorithm, seed)
    round_ = run.follower_round.planners
    both = BothRules(round_, reference(round_))
    run.follower_round.planners = both
    run.run(duration, stop_when_arrived=False)
    return both
