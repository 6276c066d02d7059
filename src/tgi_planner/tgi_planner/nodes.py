"""rclpy nodes over the planners: /swarm/state in, /swarm/plans out, at the control rate.

Executables:
- ``follower_planner``: one follower (``-p follower_id:=3``), algorithm tgi | boids | individual.
- ``swarm_planners``: many followers' planners in one node (``-p followers:=all`` or
  ``"1-5,9"``): one subscription, one publisher, the parameters declared once for all of them;
  the same plans as one ``follower_planner`` each, at a fraction of the cost (a node per follower
  would put each one's parameter services in the executor's wait set, rebuilt at every wake-up).
- ``leader_planner``: the leader's go-to-goal planner; the goal from ``goal.position`` or the
  latest ``/swarm/goal`` on the field, in the arena frame; each goal it takes (the first at
  start-up) on ``/swarm/goal_in_force``, the run's record of its goals.

A planner plans as each swarm state arrives, at most at ``control_rate`` (by the states'
stamps): a plan is made on the newest state at once, never on an older one.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from geometry_msgs.msg import PointStamped
from rclpy.node import Node
from rclpy.publisher import Publisher

from cyborg_common import plan_round
from cyborg_common.arena_frame import goal_refusal
from cyborg_common.parameter import POSITIVE, Check, ParamSpec, one_of, specs_of
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import (
    LiveParameters,
    ParameterError,
    declare_arena_frame,
    declare_parameters,
    declare_swarm,
)
from cyborg_common.ros.qos import GOAL_HISTORY, GOAL_SUBSCRIPTIONS, RELIABLE
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.swarm_state import SwarmArrays, from_msg
from cyborg_common.topics import GOAL, GOAL_IN_FORCE, PLANS, STATE
from cyborg_msgs.msg import PlanRound, SwarmState

from .boids import BoidsParams
from .conventional import GoalParams, GoalPlanner, GoalPlanners
from .factory import (
    ALGORITHMS,
    FOLLOWER_DEFAULTS,
    HOST_DEFAULTS,
    LEADER_DEFAULTS,
    TGI_RULES,
    PlanningRound,
    RoundPlanner,
    build_followers,
    build_leader,
    hears_leader,
    hosted_followers,
    tgi_params_of,
)
from .plan import Plan, round_of
from .tgi import LeaderAnnouncement, TGIFollowers, TGIParams

ALGORITHM_SPEC = ParamSpec(
    "algorithm", f"follower algorithm: {', '.join(ALGORITHMS)}", one_of(*ALGORITHMS)
)
FOLLOWER_ID_SPEC = ParamSpec("follower_id", "id of the follower this node plans for")
FOLLOWERS_SPEC = ParamSpec(
    "followers", "follower ids hosted in this process: 'all' or e.g. '1-5,9'"
)
COMMON = (
    ParamSpec(
        "control_rate", "Hz, the most plans a planner makes per second of state time", POSITIVE
    ),
)
GOAL_POSITION = ParamSpec(
    "goal.position",
    "m, [x, y] of the goal in the arena frame (until /swarm/goal says otherwise)",
    Check(lambda v: len(v) == 2 and all(map(math.isfinite, v)), "two finite numbers"),
)


def specs_for(algorithm: str) -> tuple[ParamSpec, ...]:
    """The parameters a follower of ``algorithm`` declares."""
    return COMMON + {
        # a TGI follower's rule may be gather, whose call uses the leader's controller
        **{name: (*specs_of(TGIParams), *specs_of(GoalParams)) for name in TGI_RULES},
        "boids": specs_of(BoidsParams),
        "individual": (GOAL_POSITION, *specs_of(GoalParams)),
    }.get(algorithm, ())


def round_to_msg(plans: list[Plan], state: SwarmArrays) -> PlanRound:
    """A planner's round as one PlanRound, stamped with the state it was made on."""
    return plan_round.fill_msg(PlanRound(), round_of(plans, state.stamp, state.frame_id))


Configure = Callable[[Node], tuple[RoundPlanner, float]]


class PlanningNode(Node):
    """Plans one cyborg's motion on each swarm state and publishes it on /swarm/plans (a round
    of one).

    ``configure(node)`` declares the node's parameters and returns its planner and control rate.
    """

    def __init__(self, name: str, configure: Configure):
        super().__init__(name)
        planner, control_rate = configure(self)
        publisher = self.create_publisher(PlanRound, PLANS, RELIABLE)
        self.feed = StateFeed(self, planner, publisher, control_rate)


class StateFeed:
    """Subscribes /swarm/state on ``node`` and has each planner plan on each new state as it
    arrives, at most at ``control_rate`` (:class:`PlanningRound`), publishing each round's plans
    in one message."""

    def __init__(
        self, node: Node, planners: RoundPlanner, publisher: Publisher, control_rate: float
    ):
        self.node = node
        self.publisher = publisher
        self.round = PlanningRound(planners, 1.0 / control_rate)
        self.bad_states = 0
        node.create_subscription(SwarmState, STATE, self._on_state, RELIABLE)

    def _on_state(self, msg: SwarmState) -> None:
        try:
            state = from_msg(msg)
        except ValueError as exc:
            self.bad_states += 1
            self.node.get_logger().warning(
                f"dropped a malformed swarm state ({self.bad_states} so far): {exc}",
                throttle_duration_sec=5.0,
            )
            return
        plans = self.round.plan(state)
        if plans:  # none when the state is not new or comes before the next control tick
            self.publisher.publish(round_to_msg(plans, state))


def hear_leader(node: Node, leader_id: int) -> LeaderAnnouncement:
    """The leader's announcement (``cohesion: gather``), kept from its plans on /swarm/plans."""
    announcement = LeaderAnnouncement(leader_id)

    def hear(msg: PlanRound) -> None:
        try:
            plans = plan_round.from_msg(msg)
        except ValueError:
            return  # a malformed round says nothing (the tracker counts and reports it)
        announcement.hear_round(plans)

    node.create_subscription(PlanRound, PLANS, hear, RELIABLE)
    return announcement


def announcement_for(node: Node, values: dict, leader_id: int) -> LeaderAnnouncement | None:
    """The leader's announcement when followers with the values ``values`` hear it, else None."""
    return hear_leader(node, leader_id) if hears_leader(values) else None


def declare_follower(node: Node, defaults: dict) -> dict:
    """Declare the follower parameters (algorithm, control rate, the algorithm's own) on ``node``;
    their values."""
    values = declare_parameters(node, (ALGORITHM_SPEC,), defaults)
    return values | declare_parameters(node, specs_for(values["algorithm"]), defaults)


def retune_live(node: Node, values: dict, swarm: SwarmDefinition, planners: RoundPlanner) -> None:
    """Let an operator set TGI's ranges, threshold, sectors, leader weight and gains while
    ``node`` runs (``ros2 param set``): checked as at start-up, taken from the next round."""
    if not isinstance(planners, TGIFollowers):
        return  # boids and individual control: every parameter read-only
    algorithm = values["algorithm"]
    LiveParameters(
        node,
        specs_for(algorithm),
        values,
        lambda new: tgi_params_of(algorithm, swarm, new),
        planners.retune,
    )


def configure_follower(node: Node) -> tuple[RoundPlanner, float]:
    """A ``follower_planner`` node's parameters: its ``follower_id`` and the follower ones."""
    swarm = declare_swarm(node)
    # no default in config/: each follower node is told its id (-1 = not given)
    cyborg_id = declare_parameters(node, (FOLLOWER_ID_SPEC,), {"follower_id": -1})["follower_id"]
    if cyborg_id not in swarm.follower_ids:
        raise ParameterError(
            f"follower_id must be a follower's id ({swarm.follower_ids[0]} to "
            f"{swarm.follower_ids[-1]}, not the leader {swarm.leader_id}), got {cyborg_id}"
        )
    values = declare_follower(node, FOLLOWER_DEFAULTS.load())
    announcement = announcement_for(node, values, swarm.leader_id)
    planner = build_followers(values["algorithm"], [cyborg_id], swarm, values, announcement)
    retune_live(node, values, swarm, planner)
    return planner, values["control_rate"]


class SwarmPlannersNode(Node):
    """The followers' planners hosted in one node."""

    def __init__(self) -> None:
        super().__init__("swarm_planners")
        swarm = declare_swarm(self)
        defaults = HOST_DEFAULTS.load()
        values = declare_parameters(self, (FOLLOWERS_SPEC,), defaults) | declare_follower(
            self, defaults
        )
        planners = hosted_followers(values, swarm, announcement_for(self, values, swarm.leader_id))
        retune_live(self, values, swarm, planners)
        publisher = self.create_publisher(PlanRound, PLANS, RELIABLE)
        self.feed = StateFeed(self, planners, publisher, values["control_rate"])
        self.get_logger().info(f"planning followers {values['followers']} ({values['algorithm']})")


class LeaderPlannerNode(PlanningNode):
    """The leader's planner as a node; the goal also from /swarm/goal, each one in force on
    /swarm/goal_in_force."""

    def __init__(self) -> None:
        super().__init__("leader_planner", self._configure)
        self.in_force_pub = self.create_publisher(PointStamped, GOAL_IN_FORCE, GOAL_HISTORY)
        self._publish_in_force()
        for qos in GOAL_SUBSCRIPTIONS:
            self.create_subscription(PointStamped, GOAL, self._on_goal, qos)
        goal = self.leader.goal
        self.get_logger().info(f"leading to ({goal[0]:.2f}, {goal[1]:.2f}) m")

    def _publish_in_force(self) -> None:
        msg = PointStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.arena.name
        msg.point.x, msg.point.y = (float(v) for v in self.leader.goal)
        self.in_force_pub.publish(msg)

    def _configure(self, node: Node) -> tuple[RoundPlanner, float]:
        swarm = declare_swarm(node)
        self.arena = declare_arena_frame(node)
        self.refused_goals = 0
        values = declare_parameters(
            node, (*COMMON, GOAL_POSITION, *specs_of(GoalParams)), LEADER_DEFAULTS.load()
        )
        self.leader: GoalPlanner = build_leader(swarm.leader_id, values)
        return GoalPlanners([self.leader]), values["control_rate"]

    def _on_goal(self, msg: PointStamped) -> None:
        refusal = goal_refusal(self.arena, msg.point.x, msg.point.y, msg.header.frame_id)
        if refusal is not None:
            self.refused_goals += 1
            kept = self.leader.goal
            self.get_logger().warning(
                f"refused a /swarm/goal: {refusal}; still leading to ({kept[0]:.2f}, "
                f"{kept[1]:.2f}) m ({self.refused_goals} refused so far)"
            )
            return
        if (msg.point.x, msg.point.y) == tuple(self.leader.goal):
            return  # the goal in force, again (one that came both latched and volatile)
        self.leader.set_goal((msg.point.x, msg.point.y))
        self._publish_in_force()
        self.get_logger().info(f"new goal ({msg.point.x:.2f}, {msg.point.y:.2f}) m")


def follower_main() -> None:
    """Run one follower planner."""
    main_for(lambda: PlanningNode("follower_planner", configure_follower))


def swarm_main() -> None:
    """Run the followers' planners in one node."""
    main_for(SwarmPlannersNode)


def leader_main() -> None:
    """Run the leader planner."""
    main_for(LeaderPlannerNode)
