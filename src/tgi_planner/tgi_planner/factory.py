"""Planners from parameter values (the ``config/tgi_planner.yaml`` keys), without rclpy: the
nodes and the headless batch runs build them the same way.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

from cyborg_common.config import LEADER_DEFAULTS, ConfigError, Defaults
from cyborg_common.parameter import from_values
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.swarm_state import SwarmArrays

from .boids import BoidsFollowers, BoidsParams
from .conventional import GoalParams, GoalPlanner, GoalPlanners
from .plan import Plan
from .tgi import ALGORITHM as TGI
from .tgi import COHESION, LeaderAnnouncement, TGIFollowers, TGIParams

TGI_RULES = {name: rule for rule, name in COHESION.items()}
"""TGI's algorithm names and the ``tgi.cohesion`` rule each names: ``tgi`` plans with the
configured rule (the paper's by default), ``tgi_relay`` with ``relay`` and ``tgi_gather`` with
``gather`` (our extensions)."""


def cohesion_of(values: dict[str, Any]) -> str | None:
    """The ``tgi.cohesion`` rule followers with the values ``values`` plan by: an extension's
    algorithm name turns its rule on, ``tgi`` plans by the configured one; None for a follower
    that is no TGI follower."""
    algorithm = values["algorithm"]
    if algorithm not in TGI_RULES:
        return None
    return TGI_RULES[algorithm] if algorithm != TGI else values["tgi.cohesion"]


def hears_leader(values: dict[str, Any]) -> bool:
    """Whether followers with the values ``values`` hear the leader's announcement (its plans on
    /swarm/plans): under the gather rule, however it was chosen."""
    return cohesion_of(values) == "gather"


ALGORITHMS = (*TGI_RULES, "boids", "individual")
"""Follower algorithms."""
CONFIG = LEADER_DEFAULTS.file  # the planners' config/ file
FOLLOWER_DEFAULTS = Defaults(CONFIG, "follower_planner")
HOST_DEFAULTS = Defaults(CONFIG, "swarm_planners")  # many followers in one process
STAMP_TOLERANCE = 1e-6  # s: a state one period newer by its stamp counts as one period newer


class RoundPlanner(Protocol):
    """Anything that plans a set of cyborgs together on a swarm state: one round."""

    def plan(self, state: SwarmArrays) -> list[Plan]:
        """The cyborgs' plans on ``state``."""


def _dt(values: dict[str, Any]) -> float:
    return 1.0 / values["control_rate"]


def tgi_params_of(algorithm: str, swarm: SwarmDefinition, values: dict[str, Any]) -> TGIParams:
    """The TGI rule's parameters from declared parameter values (ValueError names a bad one)."""
    # the paper counts the leader as N followers: tgi.leader_weight 0 says so
    weight = values["tgi.leader_weight"] or float(len(swarm.follower_ids))
    tgi_values = {**values, "algorithm": algorithm, "tgi.leader_weight": weight}
    tgi_values["tgi.cohesion"] = cohesion_of(tgi_values)
    return from_values(TGIParams, tgi_values, dt=_dt(values))


def build_followers(
    algorithm: str,
    follower_ids: list[int],
    swarm: SwarmDefinition,
    values: dict[str, Any],
    announcement: LeaderAnnouncement | None = None,
) -> RoundPlanner:
    """The pure planners of ``follower_ids`` from declared parameter values, planned as one round
    (TGI: all the followers' decisions together; they share the leader's ``announcement``)."""
    try:
        if algorithm in TGI_RULES:
            params = tgi_params_of(algorithm, swarm, values)
            goal = from_values(GoalParams, values, dt=_dt(values)) if hears_leader(values) else None
            return TGIFollowers(follower_ids, swarm.leader_id, params, announcement, goal)
        if algorithm == "boids":
            boids = from_values(BoidsParams, values, dt=_dt(values))
            return BoidsFollowers(follower_ids, swarm.leader_id, boids)
        if algorithm == "individual":
            goal = from_values(GoalParams, values, dt=_dt(values))
            position = tuple(values["goal.position"])
            return GoalPlanners(
                [GoalPlanner(i, goal, position, "individual") for i in follower_ids]
            )
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc
    raise ConfigError(f"algorithm must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")


def parse_followers(text: str, swarm: SwarmDefinition) -> list[int]:
    """'all' or a list such as '1-5,9' of follower ids; ConfigError for anything else."""
    if text.strip() == "all":
        return swarm.follower_ids
    ids: list[int] = []
    try:
        for part in text.split(","):
            lo, _, hi = part.strip().partition("-")
            ids.extend(range(int(lo), int(hi or lo) + 1))
    except ValueError as exc:
        raise ConfigError(f"followers must be 'all' or ids such as '1-5,9', got {text!r}") from exc
    bad = [i for i in ids if i not in swarm.follower_ids]
    if bad:
        raise ConfigError(f"followers names ids that are not followers: {bad}")
    return ids


def hosted_followers(
    values: dict[str, Any], swarm: SwarmDefinition, announcement: LeaderAnnouncement | None = None
) -> RoundPlanner:
    """The planners of the followers ``values["followers"]`` names (a ``swarm_planners`` node's, or
    a headless run's), all with the values ``values``."""
    ids = parse_followers(values["followers"], swarm)
    return build_followers(values["algorithm"], ids, swarm, values, announcement)


def build_leader(leader_id: int, values: dict[str, Any]) -> GoalPlanner:
    """The leader's goal planner from declared parameter values."""
    try:
        return GoalPlanner(
            leader_id,
            from_values(GoalParams, values, dt=_dt(values)),
            tuple(values["goal.position"]),
        )
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc


class PlanningRound:
    """Planners that plan on each new swarm state as it arrives, at most once per
    ``period`` s of state time: a plan is made on the newest state, never on an older one, and
    without waiting for a timer."""

    def __init__(self, planners: RoundPlanner, period: float):
        self.planners = planners  # one round of them per state
        self.period = period
        self._planned_stamp = -math.inf

    def due(self, stamp: float) -> bool:
        """Whether a state stamped ``stamp`` (s) is planned on: a period newer than the last."""
        return stamp >= self._planned_stamp + self.period - STAMP_TOLERANCE

    def plan(self, state: SwarmArrays | None) -> list[Plan]:
        """The plans for ``state``, or none when it is less than a period newer than the last
        state planned on."""
        if state is None or not self.due(state.stamp):
            return []
        self._planned_stamp = state.stamp
        return self.planners.plan(state)
