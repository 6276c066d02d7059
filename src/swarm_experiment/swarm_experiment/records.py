"""The typed records a run is measured from, as a bag's reader and a headless trial both write
them (pure)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = ["AppliedPulse", "GoalChange", "OnboardEstimate", "RecordedEvent"]


class AppliedPulse(NamedTuple):
    """A pulse the base station acknowledged (a /radio/applied message)."""

    time: float  # s, when its ack was read
    cyborg_id: int
    duration: float  # s
    kind: int  # cyborg_common.contract.StimulusKind
    amplitude: float = math.nan  # V, as sent (after the safety clamp); NaN where not recorded


class GoalChange(NamedTuple):
    """A goal the leader took during a run (a /swarm/goal_in_force message after the start)."""

    time: float  # s, when it took effect
    x: float  # m, arena frame
    y: float  # m


class RecordedEvent(NamedTuple):
    """Something that happened to simulated insects (an /arena/events message)."""

    time: float  # s
    kind: int  # cyborg_common.contract.ArenaEventKind
    ids: tuple[int, ...]


class OnboardEstimate(NamedTuple):
    """The onboard localisers' state at one instant, against the truth."""

    time: float  # s
    error: np.ndarray  # (n,) m, each estimate's distance from the true position
    tracked: np.ndarray  # (n,) bool, each estimate's own tracked flag
