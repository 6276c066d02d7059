"""Planning and stimulus rounds in tests: a round message made from a few plans or pulses, and
the plans or pulses, one by one, of the rounds a probe received."""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

from cyborg_common import plan_round
from cyborg_common.pulse import Pulse, fill_round, round_from_msg
from cyborg_common.stamps import seconds
from cyborg_msgs.msg import PlanRound, StimulusRound


class PlanRow(NamedTuple):
    """One cyborg's plan of a received round."""

    stamp: float  # s, the round's
    algorithm: str
    cyborg_id: int
    mode: int
    weighted_neighbour_count: float
    target_sector: int
    target_cyborg_id: int
    target: tuple[float, float]  # m
    desired_orientation: float  # rad
    desired_velocity: tuple[float, float]  # m/s


def plans_of(rounds: Iterable[PlanRound]) -> list[PlanRow]:
    """The plans of ``rounds`` in the order received."""
    rows = []
    for msg in list(rounds):
        r = plan_round.from_msg(msg)
        for k in range(len(r)):
            rows.append(
                PlanRow(
                    r.stamp,
                    r.algorithm,
                    int(r.cyborg_id[k]),
                    int(r.mode[k]),
                    float(r.weighted_neighbour_count[k]),
                    int(r.target_sector[k]),
                    int(r.target_cyborg_id[k]),
                    (float(r.target_x[k]), float(r.target_y[k])),
                    float(r.desired_orientation[k]),
                    (float(r.desired_vx[k]), float(r.desired_vy[k])),
                )
            )
    return rows


def plan_round_msg(
    plans: Iterable[tuple[int, int, float, tuple[float, float]]], algorithm: str = "tgi"
) -> PlanRound:
    """A round of ``plans``, each (cyborg id, mode, desired orientation in rad, target in m),
    with no desired velocity; unstamped."""
    ids, modes, orientations, targets = zip(*plans, strict=True)
    n = len(ids)
    target = np.array(targets, dtype=np.float64).reshape(n, 2)
    zeros = np.zeros(n)
    return plan_round.fill_msg(
        PlanRound(),
        plan_round.PlanRound(
            0.0,
            "world",
            algorithm,
            cyborg_id=np.array(ids, np.uint16),
            mode=np.array(modes, np.uint8),
            weighted_neighbour_count=np.zeros(n, np.float32),
            target_sector=np.full(n, -1, np.int16),
            target_cyborg_id=np.full(n, -1, np.int32),
            target_x=target[:, 0],
            target_y=target[:, 1],
            desired_orientation=np.array(orientations, np.float64),
            desired_x=zeros,
            desired_y=zeros,
            desired_vx=zeros,
            desired_vy=zeros,
        ),
    )


class StampedPulse(NamedTuple):
    """One pulse of a received stimulus round."""

    stamp: float  # s, the round's: the state it was decided on
    pulse: Pulse


def pulses_of(rounds: Iterable[StimulusRound]) -> list[StampedPulse]:
    """The pulses of ``rounds`` in the order received (all valid: asserted)."""
    out = []
    for msg in list(rounds):
        pulses, refused = round_from_msg(msg)
        assert not refused, refused
        out += [StampedPulse(seconds(msg.header.stamp), p) for p in pulses]
    return out


def stimulus_round_msg(*pulses: Pulse) -> StimulusRound:
    """A round of ``pulses``, unstamped."""
    return fill_round(StimulusRound(), pulses, 0.0, "world")
