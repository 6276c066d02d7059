"""The radio's safety layer: the last software between a controller and a living animal.

Every command goes through :meth:`SafetyLayer.admit`, whatever asked for it:

- refused while the e-stop is set, while the link is down (a late pulse is worse than none,
  so nothing is queued), for a backpack the swarm does not define, and for a duration or
  frequency outside the configured limits;
- refused when its amplitude, duration or frequency would be 0 in the protocol's whole mV, ms
  and Hz (a 0 Hz train is no stimulus a backpack can give);
- refused when it would take the backpack's stimulated time over ``duty_limit`` of the last
  ``duty_window`` seconds;
- amplitude clamped to ``max_amplitude`` (V), which can be configured lower than 2.5 V but never
  higher: :class:`SafetyConfig` refuses to exist above ``MAX_AMPLITUDE_V``.

Each clamp and refusal is counted per backpack.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from enum import StrEnum
from typing import ClassVar

from cyborg_common.contract import MAX_AMPLITUDE_V
from cyborg_common.duty import DutyWindow
from cyborg_common.parameter import POSITIVE, UNIT_INTERVAL, Check, check_fields, param
from cyborg_common.radio_protocol import wire_units


class Refusal(StrEnum):
    """Why a command was refused."""

    ESTOP = "estop"
    LINK_DOWN = "link_down"
    UNKNOWN_BACKPACK = "unknown_backpack"
    DUTY_CYCLE = "duty_cycle"
    BAD_COMMAND = (
        "bad_command"  # non-finite or non-positive values, or beyond duration/frequency limits
    )
    BELOW_RESOLUTION = "below_resolution"  # amplitude, duration or frequency 0 on the wire


# A backpack's amplitude may be configured lower than the contract's maximum, never higher.
AMPLITUDE_LIMIT = Check(
    lambda v: isinstance(v, (int, float)) and math.isfinite(v) and 0 < v <= MAX_AMPLITUDE_V,
    f"in (0, {MAX_AMPLITUDE_V:g}] V: it can be lowered, never raised above {MAX_AMPLITUDE_V:g} V",
)


@dataclass(frozen=True)
class SafetyConfig:
    """The safety layer's limits."""

    SECTION: ClassVar[str] = "safety."

    max_amplitude: float = param("V, amplitudes above are clamped", AMPLITUDE_LIMIT)
    duty_limit: float = param(
        "share of safety.duty_window a backpack may be stimulated", UNIT_INTERVAL
    )
    duty_window: float = param("s over which safety.duty_limit holds", POSITIVE)
    max_duration: float = param("s, longest accepted pulse train", POSITIVE)
    max_frequency: float = param("Hz, highest accepted pulse frequency", POSITIVE)

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class Admitted:
    """A command the safety layer lets through, with the amplitude to send."""

    amplitude: float  # V, after the clamp
    clamped: bool


@dataclass
class BackpackCounters:
    """One backpack's clamps, refusals and stimulated time."""

    clamped: int = 0
    refused: Counter = field(default_factory=Counter)
    stimulated_time: float = 0.0  # s, total admitted


class SafetyLayer:
    """Admits, clamps or refuses every command (see the module docstring)."""

    def __init__(self, config: SafetyConfig, backpack_ids: list[int]):
        self.config = config
        self.counters = {i: BackpackCounters() for i in backpack_ids}
        self.duty = {i: DutyWindow(config.duty_window) for i in backpack_ids}
        self.unknown_refused = 0

    def admit(
        self,
        backpack_id: int,
        amplitude: float,
        duration: float,
        frequency: float,
        now: float,
        estop: bool,
        link_up: bool,
    ) -> Admitted | Refusal:
        """Admit one command at time ``now`` (s): its amplitude to send, or why it is refused."""
        counters = self.counters.get(backpack_id)
        if counters is None:
            self.unknown_refused += 1
            return Refusal.UNKNOWN_BACKPACK
        reason = self._refusal(backpack_id, amplitude, duration, frequency, now, estop, link_up)
        if reason is not None:
            counters.refused[reason] += 1
            return reason
        clamped = amplitude > self.config.max_amplitude
        if clamped:
            counters.clamped += 1
        self.duty[backpack_id].add(now, duration)
        counters.stimulated_time += duration
        return Admitted(min(amplitude, self.config.max_amplitude), clamped)

    def _refusal(
        self,
        backpack_id: int,
        amplitude: float,
        duration: float,
        frequency: float,
        now: float,
        estop: bool,
        link_up: bool,
    ) -> Refusal | None:
        c = self.config
        if estop:
            return Refusal.ESTOP
        if not link_up:
            return Refusal.LINK_DOWN
        if (
            not all(math.isfinite(v) and v > 0 for v in (amplitude, duration, frequency))
            or duration > c.max_duration
            or frequency > c.max_frequency
        ):
            return Refusal.BAD_COMMAND
        if 0 in wire_units(min(amplitude, c.max_amplitude), duration, frequency):
            return Refusal.BELOW_RESOLUTION
        if self.duty[backpack_id].used(now) + duration > c.duty_limit * c.duty_window + 1e-9:
            return Refusal.DUTY_CYCLE
        return None
