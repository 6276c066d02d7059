"""cyborg_common.sensing: the onboard sensors' messages round-trip, and malformed ones are
refused with a ValueError (the localiser node drops and counts them)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu

from cyborg_common.sensing import (
    UNKNOWN_VARIANCE,
    ImuReading,
    ImuSample,
    UwbRound,
    fill_imu_msg,
    fill_ranges_msg,
    fill_speeds_msg,
    imu_from_msg,
    ranges_from_msg,
    speeds_from_msg,
)
from cyborg_msgs.msg import StepSpeeds, UwbRanges


def cdr(msg):
    """``msg`` through its CDR bytes, as a subscriber receives it."""
    return deserialize_message(serialize_message(msg), type(msg))


def test_an_imu_reading_round_trips_through_cdr():
    reading = ImuReading(12.5, 0.2, -2.9, 0.04, 1e-4)
    msg = cdr(fill_imu_msg(Imu(), reading, "cyborg03"))
    back = imu_from_msg(msg)
    assert back.stamp == pytest.approx(12.5) and back.yaw == pytest.approx(-2.9)
    assert (back.yaw_rate, back.yaw_variance, back.yaw_rate_variance) == pytest.approx(
        (0.2, 0.04, 1e-4)
    )
    # orientation and rate given (element 0 not -1), roll and pitch unknown, no acceleration
    assert msg.orientation_covariance[0] == msg.angular_velocity_covariance[4] == UNKNOWN_VARIANCE
    assert msg.linear_acceleration_covariance[0] == -1.0
    msg.angular_velocity.z = math.nan
    with pytest.raises(ValueError, match="non-finite"):
        imu_from_msg(msg)
    msg.angular_velocity.z = 0.2
    msg.angular_velocity_covariance[8] = -1.0  # "not measured" is no variance to fuse
    with pytest.raises(ValueError, match="bad variance"):
        imu_from_msg(msg)


def test_speeds_and_ranges_round_trip_and_malformed_ones_are_refused():
    sample = ImuSample(
        3.0, np.zeros(3), np.zeros(3), np.zeros(3), 1e-4, np.array([0.01, 0.0, 0.05]), 4e-6
    )
    speeds = cdr(fill_speeds_msg(StepSpeeds(), sample))
    stamp, ids, speed, _var = speeds_from_msg(speeds)
    assert stamp == 3.0 and list(ids) == [0, 1, 2] and speed == pytest.approx([0.01, 0.0, 0.05])
    speeds.variance = [4e-6, math.nan, 4e-6]
    with pytest.raises(ValueError, match="variance"):
        speeds_from_msg(speeds)
    speeds.speed = [0.1]
    with pytest.raises(ValueError, match="lengths"):
        speeds_from_msg(speeds)

    r = UwbRound(
        4.0,
        np.array([0, 1]),
        np.array([1, 2]),
        np.array([False, True]),
        np.array([0.8, 2.1]),
        np.array([0.01, 0.01]),
    )
    msg = cdr(fill_ranges_msg(UwbRanges(), r, "world"))
    back = ranges_from_msg(msg)
    assert list(back.to_anchor) == [False, True] and back.distance == pytest.approx([0.8, 2.1])
    msg.distance = [0.8, math.nan]
    with pytest.raises(ValueError, match="NaN"):
        ranges_from_msg(msg)
    msg.distance, msg.variance = [0.8, 2.1], [0.01, 0.0]
    with pytest.raises(ValueError, match="variance"):
        ranges_from_msg(msg)
