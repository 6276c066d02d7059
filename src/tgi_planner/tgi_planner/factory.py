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

from .boids import BoidsFollower, BoidsParams
from .conventional import GoalParams, GoalPlanner
from .neighbourhood import SensingGraph
from .plan import Plan
from .tgi import ALGORITHM as TGI
from .tgi import COHESION, LeaderAnnouncement, TGIFollower, TGIParams

TGI_RULES = {name: rule for rule, name in COHESION.items()}
"""TGI's algorithm names and the ``tgi.cohesion`` rule each names: ``tgi`` plans with the
configured rule (the paper's by default), ``tgi_relay`` with ``relay`` and ``tgi_gather`` with
``gather`` (our extensions)."""


def cohesion_of(v: dict[str, Any]) -> str | None:
    """The ``tgi.cohesion`` rule followers with the values ``v`` plan by: an extension's
    algorithm name turns its rule on, ``tgi`` plans by the configured one; None for a follower
    that is no TGI follower."""
    algorithm = v["algorithm"]
    if algorithm not in TGI_RULES:
        return None
    return TGI_RULES[algorithm] if algorithm != TGI else v["tgi.cohesion"]


def hears_leader(v: dict[str, Any]) -> bool:
    """Whether followers with the values ``v`` hear the leader's announcement (its plans on
    /swarm/plans): under the gather rule, however it was chosen."""
    return cohesion_of(v) == "gather"


ALGORITHMS = (*TGI_RULES, "boids", "individual")
"""Follower algorithms."""
CONFIG = LEADER_DEFAULTS.file  # the planners' config/ file
FOLLOWER_DEFAULTS = Defaults(CONFIG, "follower_planner")
HOST_DEFAULTS = Defaults(CONFIG, "swarm_planners")  # many followers in one process
STAMP_TOLERANCE = 1e-6  # s: a state one period newer by its stamp counts as one period newer


class Planner(Protocol):
    """Anything that plans one cyborg's motion on a swarm state."""

    def plan(self, state: SwarmArrays) -> Plan:
        """The cyborg's plan on ``state``."""


def _dt(values: dict[str, Any]) -> float:
    return 1.0 / values["control_rate"]


def build_follower(
    algorithm: str,
    cyborg_id: int,
    swarm: SwarmDefinition,
    v: dict[str, Any],
    sensing_graph: SensingGraph | None = None,
    announcement: LeaderAnnouncement | None = None,
) -> Planner:
    """The pure planner for one follower from declared parameter values (TGI followers planned
    together may share a ``sensing_graph`` and the leader's ``announcement``)."""
    try:
        if algorithm in TGI_RULES:
            # the paper counts the leader as N followers: tgi.leader_weight 0 says so
            weight = v["tgi.leader_weight"] or float(len(swarm.follower_ids))
            values = {**v, "algorithm": algorithm, "tgi.leader_weight": weight}
            values["tgi.cohesion"] = cohesion_of(values)
            return TGIFollower(
                cyborg_id,
                swarm.leader_id,
                from_values(TGIParams, values, dt=_dt(v)),
                sensing_graph,
                announcement,
            )
        if algorithm == "boids":
            return BoidsFollower(cyborg_id, swarm.leader_id, from_values(BoidsParams, v, dt=_dt(v)))
        if algorithm == "individual":
            goal = from_values(GoalParams, v, dt=_dt(v))
            return GoalPlanner(cyborg_id, goal, tuple(v["goal.position"]), "individual")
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


def build_followers(
    v: dict[str, Any], swarm: SwarmDefinition, announcement: LeaderAnnouncement | None = None
) -> list[Planner]:
    """The planners of the followers ``v["followers"]`` names, all with the values ``v`` and
    one sensing graph and leader's ``announcement`` between them."""
    shared = SensingGraph(v["tgi.sensing_range"]) if v["algorithm"] in TGI_RULES else None
    return [
        build_follower(v["algorithm"], i, swarm, v, shared, announcement)
        for i in parse_followers(v["followers"], swarm)
    ]


def build_leader(leader_id: int, v: dict[str, Any]) -> GoalPlanner:
    """The leader's goal planner from declared parameter values."""
    try:
        return GoalPlanner(
            leader_id, from_values(GoalParams, v, dt=_dt(v)), tuple(v["goal.position"])
        )
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc


class PlanningRound:
    """A set of planners that plan on each new swarm state as it arrives, at most once per
    ``period`` s of state time: a plan is made on the newest state, never on an older one, and
    without waiting for a timer."""

    def __init__(self, planners: list[Planner], period: float):
        self.planners = planners
        self.period = period
        self._planned_stamp = -math.inf

    def plan(self, state: SwarmArrays | None) -> list[Plan]:
        """The plans for ``state``, or none when it is less than a period newer than the last
        state planned on."""
        if state is None or state.stamp < self._planned_stamp + self.period - STAMP_TOLERANCE:
            return []
        self._planned_stamp = state.stamp
        return [planner.plan(state) for planner in self.planners]
