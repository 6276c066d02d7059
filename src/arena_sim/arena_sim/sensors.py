"""Emulated onboard sensing: what each backpack's IMU and UWB radio would measure (the paper's
Discussion: "a low-power IMU ... speed derived from step frequency ... UWB modules ... to
periodically update each insect's position using precise distance measurements").

From the engine's true poses at the end of each physics step:

- the IMU, at ``imu.rate``: the gyroscope's yaw rate with white noise and a bias (an initial
  offset plus a random walk), the orientation the backpack integrates from it (so it drifts), and
  a walking speed inferred from the step frequency (a per-cyborg scale error plus noise);
- UWB two-way ranging, at ``uwb.rate``: one exchange per pair of cyborgs, and per cyborg and
  fixed anchor, within ``uwb.range_limit``, with Gaussian noise; a line of sight through a rock
  reads long (a positive, exponentially distributed bias); an exchange is lost with
  ``uwb.drop_probability``.

Every value and its source (or the assumption it is) is in ``src/arena_sim/README.md``. The
sensors draw from their own generator, so turning them on never changes the insects' run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cyborg_common.parameter import NON_NEGATIVE, POSITIVE, check_fields, param
from cyborg_common.sensing import ImuSample, UwbRound

from .arena import Arena

__all__ = ["ImuParams", "OnboardSensors", "UwbParams"]

LOS_SAMPLES = 12  # points along a line of sight tested for a rock (the rocks are >= 5 cm)


@dataclass(frozen=True)
class ImuParams:
    """The backpack IMU's rate and noise."""

    SECTION: ClassVar[str] = "imu."

    rate: float = param("Hz, IMU samples per second", POSITIVE)
    gyro_noise_density: float = param("rad/s/sqrt(Hz), white noise of the yaw rate", NON_NEGATIVE)
    gyro_bias_initial: float = param("rad/s, std of each gyro's offset at the start", NON_NEGATIVE)
    gyro_bias_walk: float = param("rad/s^2/sqrt(Hz), random walk of the gyro bias", NON_NEGATIVE)
    speed_scale_error: float = param(
        "fraction, std of each cyborg's step-frequency speed scale error", NON_NEGATIVE
    )
    speed_noise: float = param("m/s, std of the step-frequency speed's noise", NON_NEGATIVE)

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class UwbParams:
    """The UWB radios' ranging: rate, reach, noise, outliers, losses."""

    SECTION: ClassVar[str] = "uwb."

    rate: float = param("Hz, ranging rounds per second (every pair once per round)", POSITIVE)
    range_limit: float = param("m, the longest distance an exchange completes over", POSITIVE)
    range_noise: float = param("m, std of a line-of-sight distance", NON_NEGATIVE)
    nlos_bias_mean: float = param("m, mean extra distance through a rock", NON_NEGATIVE)
    drop_probability: float = param("probability an exchange is lost", NON_NEGATIVE)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.drop_probability >= 1.0:
            raise ValueError(f"uwb.drop_probability must be < 1, got {self.drop_probability}")


class OnboardSensors:
    """IMU and UWB of ``n`` backpacks in ``arena``, with fixed ``anchors`` ((k, 2) m)."""

    def __init__(
        self,
        n: int,
        imu: ImuParams,
        uwb: UwbParams,
        anchors: np.ndarray,
        arena: Arena,
        rng: np.random.Generator,
    ):
        self.n, self.imu, self.uwb, self.arena, self.rng = n, imu, uwb, arena, rng
        self.anchors = np.asarray(anchors, float).reshape(-1, 2)
        self.bias = rng.normal(0.0, imu.gyro_bias_initial, n)  # rad/s
        self.speed_scale = 1.0 + rng.normal(0.0, imu.speed_scale_error, n)
        self.yaw: np.ndarray | None = None  # the integrated yaw, from the true one at the start
        self.started = 0.0  # s, when integration began
        self.next_imu, self.next_uwb = 1, 1  # sample k is at k / rate
        # the exchanges a round tries, the same every round: each pair of cyborgs, then each
        # cyborg with each anchor
        pair_from, self.pair_to = np.triu_indices(n, 1)
        k = len(self.anchors)
        anchor_from, anchor_index = np.divmod(np.arange(n * k), k) if k else (pair_from[:0],) * 2
        self.from_id = np.concatenate((pair_from, anchor_from))
        self.to_id = np.concatenate((self.pair_to, anchor_index))
        self.to_anchor = np.arange(len(self.from_id)) >= len(pair_from)
        self.anchor_ends = self.anchors[anchor_index]  # m, where each anchor exchange ends

    def sample(
        self,
        t0: float,
        t1: float,
        yaw0: np.ndarray,
        yaw1: np.ndarray,
        pos1: np.ndarray,
        speed: np.ndarray,
    ) -> tuple[list[ImuSample], list[UwbRound]]:
        """The samples with stamps in (t0, t1] of a physics step from yaws ``yaw0`` to ``yaw1``
        (rad), ending at positions ``pos1`` ((n, 2) m) with walking speeds ``speed`` ((n,) m/s);
        the step's true yaw rate and speed hold through it (a step is 50 ms)."""
        dt = t1 - t0
        yaw_rate = np.mod(yaw1 - yaw0 + math.pi, 2 * math.pi) - math.pi
        yaw_rate = yaw_rate / dt if dt > 0 else np.zeros(self.n)
        if self.yaw is None:
            self.yaw, self.started = yaw0.copy(), t0  # aligned when the insects are released
        imus = [self._imu(t, yaw_rate, speed) for t in self._due("next_imu", self.imu.rate, t1)]
        rounds = [self._round(t, pos1) for t in self._due("next_uwb", self.uwb.rate, t1)]
        return imus, rounds

    def _due(self, counter: str, rate: float, t1: float) -> list[float]:
        last = math.floor(t1 * rate + 1e-9)
        first = getattr(self, counter)
        setattr(self, counter, max(first, last + 1))
        return [k / rate for k in range(first, last + 1)]

    def _imu(self, stamp: float, yaw_rate: np.ndarray, speed: np.ndarray) -> ImuSample:
        p, period = self.imu, 1.0 / self.imu.rate
        # discrete white noise and bias walk from their densities (Kalibr's IMU noise model)
        self.bias += self.rng.normal(0.0, p.gyro_bias_walk * math.sqrt(period), self.n)
        white = self.rng.normal(0.0, p.gyro_noise_density / math.sqrt(period), self.n)
        measured = yaw_rate + self.bias + white
        assert self.yaw is not None  # aligned at the first sample (step)
        self.yaw = np.mod(self.yaw + measured * period + math.pi, 2 * math.pi) - math.pi
        elapsed = stamp - self.started
        variance = (
            p.gyro_noise_density**2 * elapsed
            + p.gyro_bias_initial**2 * elapsed**2
            + p.gyro_bias_walk**2 * elapsed**3 / 3
        )
        speed_noise = self.rng.normal(0.0, p.speed_noise, self.n)
        measured_speed = np.maximum(speed * self.speed_scale + speed_noise, 0.0)
        variance_speed = p.speed_noise**2 + (p.speed_scale_error * float(np.mean(speed))) ** 2
        return ImuSample(
            stamp,
            measured,
            self.yaw.copy(),
            np.full(self.n, variance),
            p.gyro_noise_density**2 / period,
            measured_speed,
            variance_speed,
        )

    def _round(self, stamp: float, pos: np.ndarray) -> UwbRound:
        u = self.uwb
        starts = pos[self.from_id]
        ends = np.concatenate((pos[self.pair_to], self.anchor_ends))
        true = np.linalg.norm(ends - starts, axis=1)
        keep = (true <= u.range_limit) & (self.rng.random(len(true)) >= u.drop_probability)
        starts, ends, true = starts[keep], ends[keep], true[keep]
        distance = true + self.rng.normal(0.0, u.range_noise, len(true))
        blocked = self._through_rock(starts, ends)
        if u.nlos_bias_mean > 0:
            distance[blocked] += self.rng.exponential(u.nlos_bias_mean, int(blocked.sum()))
        return UwbRound(
            stamp,
            self.from_id[keep],
            self.to_id[keep],
            self.to_anchor[keep],
            np.maximum(distance, 0.0),
            np.full(len(distance), max(u.range_noise**2, 1e-6)),
        )

    def _through_rock(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """(m,) whether each line of sight passes through a rock."""
        if not self.arena.rocks or not len(starts):
            return np.zeros(len(starts), bool)
        s = np.linspace(0.0, 1.0, LOS_SAMPLES)[1:-1]
        points = starts[:, None, :] + s[None, :, None] * (ends - starts)[:, None, :]
        inside = self.arena.rock_distance(points.reshape(-1, 2)) < 0
        return np.asarray(inside.reshape(len(starts), -1).any(axis=1))
