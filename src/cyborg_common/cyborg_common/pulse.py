"""A pulse train asked for one cyborg: what cyborg_msgs/Stimulus carries, without rclpy.

The tracker produces them, a round at a time on ``/swarm/stimulus`` (cyborg_msgs/StimulusRound:
:func:`fill_round`, :func:`round_from_msg`), the radio driver sends them, and ``/radio/applied``
reports them one by one (cyborg_msgs/Stimulus: :func:`fill_msg`): the one mapping to and from
the messages, for every node (duck-typed on the message object, like
:mod:`cyborg_common.swarm_state`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .contract import StimulusKind
from .stamps import to_parts
from .swarm_state import as_array, equal_lengths

__all__ = ["Pulse", "RoundPulses", "fill_msg", "fill_round", "round_from_msg"]

_VALUES = ("amplitude", "duration", "pulse_frequency", "heading_error", "speed")
# StimulusRound's arrays (the fields of Pulse) and their array typecodes
_ROUND_COLUMNS = {"cyborg_id": "H", "kind": "B", **dict.fromkeys(_VALUES, "f")}
_KINDS = frozenset(int(k) for k in StimulusKind)


@dataclass(frozen=True)
class Pulse:
    """One pulse train for one cyborg."""

    cyborg_id: int
    kind: StimulusKind
    amplitude: float  # V
    duration: float  # s of the pulse train
    pulse_frequency: float  # Hz within the train
    heading_error: float = 0.0  # rad, theta_i when it was decided
    speed: float = 0.0  # m/s, v_i when it was decided


def fill_msg(msg, pulse: Pulse):
    """Write ``pulse`` into a cyborg_msgs/Stimulus (the header is the caller's); returns ``msg``."""
    msg.cyborg_id, msg.kind, msg.amplitude = pulse.cyborg_id, int(pulse.kind), pulse.amplitude
    msg.duration, msg.pulse_frequency = pulse.duration, pulse.pulse_frequency
    msg.heading_error, msg.speed = pulse.heading_error, pulse.speed
    return msg


def fill_round(msg, pulses: Sequence[Pulse], stamp: float, frame_id: str):
    """Write ``pulses``, decided on the swarm state of ``stamp`` (s) in ``frame_id``, into a
    cyborg_msgs/StimulusRound; returns ``msg``."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = to_parts(stamp)
    msg.header.frame_id = frame_id
    for name, typecode in _ROUND_COLUMNS.items():
        setattr(msg, name, as_array(typecode, np.array([getattr(p, name) for p in pulses])))
    return msg


class RoundPulses(NamedTuple):
    """What a cyborg_msgs/StimulusRound asks for."""

    pulses: list[Pulse]  # the valid ones, in the round's order
    refused: list[str]  # why each other one was refused: "cyborg 3: non-finite amplitude"


def round_from_msg(msg) -> RoundPulses:
    """The pulses a cyborg_msgs/StimulusRound asks for. A pulse of a kind the contract lacks or
    with a non-finite field is refused (none may reach a published message); ValueError when
    the arrays disagree in length, so a malformed round is refused whole."""
    columns = {name: list(getattr(msg, name)) for name in _ROUND_COLUMNS}
    equal_lengths("StimulusRound", columns)
    pulses, refused = [], []
    for row in zip(*columns.values(), strict=True):
        cyborg_id, kind, *values = row
        reason = _refusal(kind, values)
        if reason is None:
            pulses.append(Pulse(int(cyborg_id), StimulusKind(kind), *map(float, values)))
        else:
            refused.append(f"cyborg {cyborg_id}: {reason}")
    return RoundPulses(pulses, refused)


def _refusal(kind: int, values: list[float]) -> str | None:
    if kind not in _KINDS:
        return f"unknown stimulus kind {kind}"
    names = [name for name, value in zip(_VALUES, values, strict=True) if not math.isfinite(value)]
    return f"non-finite {', '.join(names)}" if names else None
