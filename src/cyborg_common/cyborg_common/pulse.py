"""A pulse train asked for one cyborg: what cyborg_msgs/Stimulus carries, without rclpy.

The tracker produces them, the radio driver sends them, and ``/radio/applied`` reports them;
:func:`fill_msg` and :func:`from_msg` are the one mapping to and from the message, for every node
(duck-typed on the message object, like :mod:`cyborg_common.swarm_state`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .contract import StimulusKind

__all__ = ["Pulse", "fill_msg", "from_msg"]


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


def from_msg(msg) -> Pulse:
    """The pulse a cyborg_msgs/Stimulus asks for; ValueError for a kind the contract lacks or a
    non-finite field (none may reach a published message)."""
    try:
        kind = StimulusKind(msg.kind)
    except ValueError as exc:
        raise ValueError(f"unknown stimulus kind {msg.kind}") from exc
    values = {
        name: getattr(msg, name)
        for name in ("amplitude", "duration", "pulse_frequency", "heading_error", "speed")
    }
    bad = [name for name, value in values.items() if not math.isfinite(value)]
    if bad:
        raise ValueError(f"non-finite {', '.join(bad)}")
    return Pulse(
        msg.cyborg_id,
        kind,
        msg.amplitude,
        msg.duration,
        msg.pulse_frequency,
        msg.heading_error,
        msg.speed,
    )
