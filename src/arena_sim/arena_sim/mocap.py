"""Emulated motion capture: what a VICON system would report of the insects' markers.

Frames at ``rate`` (Hz) on the simulation clock, each the true pose interpolated to the frame
time, with Gaussian position noise and a little yaw noise; the marker height follows the
terrain, and an overturned insect's marker is upside down (roll pi). A body in an occlusion
episode (random: ``occlusion_rate`` per body, exponential durations of mean
``occlusion_mean``; or scripted, e.g. the paper's leader-marker loss of more than 5 s) is simply
absent from the frame: never a zero pose, never a stale one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cyborg_common.mocap_frame import PoseFrame
from cyborg_common.parameter import NON_NEGATIVE, POSITIVE, check_fields, param


@dataclass(frozen=True)
class ScriptedOcclusion:
    """A scripted marker loss of one body (the paper's Exp 2: the leader's, for more than 5 s)."""

    body_index: int
    start: float  # s, simulation time
    duration: float  # s


def parse_scripted(text: str, bodies: Sequence[str]) -> list[ScriptedOcclusion]:
    """'cyborg00@60+6, cyborg03@100+2' -> occlusions; '' -> none."""
    out = []
    for item in filter(None, (s.strip() for s in text.split(","))):
        try:
            body, rest = item.split("@")
            start, duration = rest.split("+")
            out.append(ScriptedOcclusion(bodies.index(body), float(start), float(duration)))
        except ValueError:
            raise ValueError(
                f"scripted occlusion {item!r} must look like 'cyborg00@60+6' with a known body"
            ) from None
    return out


@dataclass(frozen=True)
class MocapParams:
    """The emulated mocap's rate, noise and occlusions."""

    SECTION: ClassVar[str] = "mocap."

    rate: float = param("Hz, mocap frame rate", POSITIVE)
    position_noise: float = param("m, std of the position noise", NON_NEGATIVE)
    yaw_noise: float = param("rad, std of the yaw noise", NON_NEGATIVE)
    occlusion_rate: float = param("1/s per body: random marker dropouts", NON_NEGATIVE)
    occlusion_mean: float = param("s, mean dropout duration", POSITIVE)
    scripted: tuple[ScriptedOcclusion, ...] = ()  # from mocap.scripted_occlusions

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class MocapFrame:
    """One mocap frame: every body's pose at ``stamp``, and which bodies it shows."""

    number: int  # frame k is at k / rate s
    stamp: float  # s
    visible: np.ndarray  # (n,) bool
    position: np.ndarray  # (n, 3) m
    orientation: np.ndarray  # (n, 4) quaternion x, y, z, w

    def shown(self, bodies: Sequence[str]) -> PoseFrame:
        """What a multi-body mocap driver reports of this frame: the visible bodies only."""
        idx = np.flatnonzero(self.visible)
        return PoseFrame(
            self.stamp,
            self.number,
            tuple(bodies[int(i)] for i in idx),
            self.position[idx],
            self.orientation[idx],
        )


class MocapEmulator:
    """Emulated motion capture of ``n`` bodies, from its own seeded generator."""

    def __init__(self, n: int, params: MocapParams, rng: np.random.Generator):
        p = params
        if any(not 0 <= s.body_index < n for s in p.scripted):
            raise ValueError("mocap: a scripted occlusion names a body that does not exist")
        self.n, self.period = n, 1.0 / p.rate
        self.position_noise, self.yaw_noise = p.position_noise, p.yaw_noise
        self.occlusion_rate, self.occlusion_mean = p.occlusion_rate, p.occlusion_mean
        self.scripted = p.scripted
        self.rng = rng
        self.occluded_until = np.full(n, -math.inf)
        self.next_index = 1  # frame k is at k * period

    def frames(
        self,
        t0: float,
        t1: float,
        pos0: np.ndarray,
        pos1: np.ndarray,
        yaw0: np.ndarray,
        yaw1: np.ndarray,
        z: np.ndarray,
        flipped: np.ndarray,
    ) -> list[MocapFrame]:
        """The frames with stamps in (t0, t1], interpolating the true poses between the two
        instants."""
        last = math.floor(t1 / self.period + 1e-9)
        if last < self.next_index:
            return []
        numbers = np.arange(self.next_index, last + 1)
        stamps = numbers * self.period
        self.next_index = last + 1
        k = len(stamps)
        a = ((stamps - t0) / (t1 - t0) if t1 > t0 else np.ones(k))[:, None]
        dyaw = np.mod(yaw1 - yaw0 + math.pi, 2 * math.pi) - math.pi
        noise = self.rng.normal(0.0, 1.0, (k, self.n, 4))
        position = np.empty((k, self.n, 3))
        position[:, :, :2] = (
            pos0 + a[:, :, None] * (pos1 - pos0) + self.position_noise * noise[:, :, :2]
        )
        position[:, :, 2] = z + self.position_noise * noise[:, :, 2]
        q = quaternion(yaw0 + a * dyaw + self.yaw_noise * noise[:, :, 3], flipped)
        dropout = self.rng.random((k, self.n)) < self.occlusion_rate * self.period
        return [
            MocapFrame(
                int(numbers[f]),
                float(stamps[f]),
                self._visible(stamps[f], dropout[f]),
                position[f],
                q[f],
            )
            for f in range(k)
        ]

    def _visible(self, stamp: float, dropout: np.ndarray) -> np.ndarray:
        """Which bodies the frame at ``stamp`` shows; ``dropout`` marks where a new occlusion
        starts."""
        starts = dropout & (self.occluded_until <= stamp)
        if starts.any():
            self.occluded_until[starts] = stamp + self.rng.exponential(
                self.occlusion_mean, int(starts.sum())
            )
        visible = self.occluded_until <= stamp
        for s in self.scripted:
            if s.start <= stamp < s.start + s.duration:
                visible[s.body_index] = False
        return visible


def quaternion(yaw: np.ndarray, flipped: np.ndarray) -> np.ndarray:
    """(..., 4) x, y, z, w of yaw about z, then a roll of pi for flipped (overturned) bodies,
    for yaw of any shape (..., n) and flipped of shape (n,).
    """
    c, s = np.cos(yaw / 2), np.sin(yaw / 2)
    q = np.zeros((*yaw.shape, 4))
    # q_yaw = (0, 0, s, c); q_yaw * q_roll(pi) with q_roll(pi) = (1, 0, 0, 0) is (c, s, 0, 0)
    q[..., 0] = np.where(flipped, c, 0.0)
    q[..., 1] = np.where(flipped, s, 0.0)
    q[..., 2] = np.where(flipped, 0.0, s)
    q[..., 3] = np.where(flipped, 0.0, c)
    return q
