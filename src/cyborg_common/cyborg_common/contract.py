"""The interface contract's constants, defined once for every core (pure: no rclpy).

Each enum mirrors the constants of one ``cyborg_msgs`` message (named in its docstring);
``src/cyborg_common/test/test_contract.py`` checks every member against the generated message class,
so a ``.msg`` change cannot silently disagree with the cores.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = [
    "GOAL_AREA_RADIUS",
    "MAX_AMPLITUDE_V",
    "STEERED_MODES",
    "ArenaEventKind",
    "Channel",
    "Condition",
    "LinkState",
    "PlanMode",
    "Role",
    "StimulusKind",
]

MAX_AMPLITUDE_V = 2.5
"""V: the highest amplitude a G. portentosa backpack may ever apply (the paper's bound)."""

GOAL_AREA_RADIUS = 0.6
"""m from the goal point: the goal area, where the swarm has gathered (the arrival rule's, and the
meeting place of the extensions that call followers in). Followers that gather round a leader at
the goal in TGI's free motion keep about the free range (0.3 m) between neighbours, and 20 of
them spread that way cover a disc of about 0.6 m radius; the leader's own goal region (0.4 m)
is one cyborg's arrival, too small for the crowd."""


class StimulusKind(IntEnum):
    """cyborg_msgs/Stimulus ``KIND_*``: which electrodes a pulse train drives."""

    LEFT = 0  # the insect turns left: Channel.TURN_LEFT
    RIGHT = 1  # the insect turns right: Channel.TURN_RIGHT
    ACCELERATE = 2  # the insect runs forward: Channel.CERCI


class Channel(IntEnum):
    """A backpack's stimulation channels (the radio protocol's channel byte), named by the
    motion they evoke. Antennal turns are contraversive: stimulating the right antenna turns the
    insect left (Erickson et al. 2015, PLoS ONE 10: e0134348; Latif and Bozkurt 2012, IEEE
    EMBC), so TURN_LEFT drives the right antenna's electrodes."""

    TURN_LEFT = 0  # electrodes in the right antenna
    TURN_RIGHT = 1  # electrodes in the left antenna
    CERCI = 2  # electrodes in both cerci: the insect runs forward


class PlanMode(IntEnum):
    """cyborg_msgs/PlanRound ``MODE_*``."""

    HOLD = 0
    FREE_MOTION = 1
    MOVE_TOWARD_CROWD = 2
    GO_TO_GOAL = 3
    FLOCK = 4


STEERED_MODES = frozenset({PlanMode.MOVE_TOWARD_CROWD, PlanMode.GO_TO_GOAL, PlanMode.FLOCK})
"""Plan modes that carry a desired motion; in the others no stimulus is applied."""


class Role(IntEnum):
    """cyborg_msgs/SwarmState ``ROLE_*``."""

    LEADER = 0
    FOLLOWER = 1


class Condition(IntEnum):
    """cyborg_msgs/SwarmState ``CONDITION_*``: what a simulated insect is doing."""

    WALKING = 0
    RESTING = 1
    RESPONDING = 2
    ENTANGLED = 3
    WEDGED = 4
    OVERTURNED = 5


class LinkState(IntEnum):
    """cyborg_msgs/BackpackStatus ``LINK_*``."""

    UNKNOWN = 0
    UP = 1
    DOWN = 2


class ArenaEventKind(IntEnum):
    """cyborg_msgs/ArenaEvent kinds."""

    ENTANGLEMENT_START = 0
    ENTANGLEMENT_END = 1
    OVERTURN = 2
    RECOVERY = 3
    WEDGED = 4
    FREED = 5
    REACHED_GOAL = 6
