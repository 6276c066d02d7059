"""cyborg_msgs: every message survives rclpy's CDR round trip, and an independent CDR reader
(rosbags' typestore, built from the .msg text alone) decodes the same bytes to the same values.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from cyborg_common import mocap_frame, plan_round
from cyborg_common.contract import StimulusKind
from cyborg_common.plan_round import PlanRound
from cyborg_common.pulse import Pulse, fill_round, round_from_msg
from cyborg_common.swarm_state import SwarmArrays, fill_msg, from_msg
from cyborg_msgs.msg import (
    ArenaEvent,
    BackpackStatus,
    MocapFrame,
    Stimulus,
    StimulusRound,
    SwarmState,
)
from cyborg_msgs.msg import PlanRound as PlanRoundMsg
from cyborg_test_common import ROOT

MSG_DIR = ROOT / "src" / "cyborg_msgs" / "msg"


@pytest.fixture(scope="module")
def typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"cyborg_msgs/msg/{path.stem}"))
    store.register(types)
    return store


def sample_swarm_state() -> SwarmState:
    s = SwarmArrays.empty(5, stamp=12.25, frame_id="world")
    s.id[:] = [0, 1, 2, 3, 7]
    s.role[:] = [0, 1, 1, 1, 1]
    s.tracked[:] = [True, True, False, True, True]
    s.last_valid_pose_time[:] = [12.25, 12.2, 9.5, 12.25, 12.1]
    s.x[:] = [0.1, -1.5, 2.0, 0.0, 1.75]
    s.y[:] = [0.2, 0.3, -0.4, 1.0, -1.75]
    s.heading[:] = [0.0, math.pi, -math.pi / 2, 1.0, -3.0]
    s.vx[:] = [0.03, 0.0, 0.0, -0.01, 0.02]
    s.vy[:] = [0.0, 0.03, 0.0, 0.01, -0.02]
    s.speed[:] = np.hypot(s.vx, s.vy)
    s.moving_direction[:] = np.arctan2(s.vy, s.vx)
    return fill_msg(SwarmState(), s)


def sample_round() -> PlanRound:
    return PlanRound(
        stamp=3.5,
        frame_id="world",
        algorithm="tgi",
        cyborg_id=np.array([4, 7, 19], np.uint16),
        mode=np.array([2, 1, 0], np.uint8),
        weighted_neighbour_count=np.array([3.5, 7.0, 0.0], np.float32),
        target_sector=np.array([17, -1, -1], np.int16),
        target_cyborg_id=np.array([0, -1, -1], np.int32),
        target_x=np.array([1.0, 0.0, 0.0]),
        target_y=np.array([2.0, 0.0, 0.0]),
        desired_orientation=np.array([-2.5, 0.0, 0.0]),
        desired_x=np.array([0.5, 0.0, 0.0]),
        desired_y=np.array([0.25, 0.0, 0.0]),
        desired_vx=np.array([-0.1, 0.0, 0.0]),
        desired_vy=np.array([0.05, 0.0, 0.0]),
    )


def sample_plan_round() -> PlanRoundMsg:
    return plan_round.fill_msg(PlanRoundMsg(), sample_round())


SAMPLE_PULSES = [
    Pulse(19, StimulusKind.ACCELERATE, 2.5, 0.5, 50.0, -0.25, 0.015625),
    Pulse(3, StimulusKind.LEFT, 1.5, 0.5, 50.0, 1.25, 0.0),
]


def sample_stimulus_round() -> StimulusRound:
    return fill_round(StimulusRound(), SAMPLE_PULSES, 8.25, "world")


def sample_stimulus() -> Stimulus:
    return Stimulus(
        cyborg_id=19,
        kind=Stimulus.KIND_ACCELERATE,
        amplitude=2.5,
        duration=0.5,
        pulse_frequency=50.0,
        heading_error=-0.25,
        speed=0.015625,
    )


def sample_status() -> BackpackStatus:
    return BackpackStatus(
        cyborg_id=2,
        link_state=BackpackStatus.LINK_UP,
        battery=3.75,
        link_quality=0.5,
        frames_sent=100,
        frames_acked=98,
        frames_dropped=2,
        commands_clamped=1,
        commands_refused=4,
        stimulated_time=12.5,
        estop=True,
    )


def sample_event() -> ArenaEvent:
    e = ArenaEvent(kind=ArenaEvent.ENTANGLEMENT_START, cyborg_ids=[3, 11])
    e.position.x, e.position.y = 1.25, -0.5
    return e


def sample_pose_frame() -> mocap_frame.PoseFrame:
    return mocap_frame.PoseFrame(
        stamp=7.01,
        frame_number=701,
        body_names=("cyborg00", "cyborg03"),
        position=np.array([[0.5, 1.25, 0.02], [3.0, -0.125, 0.0]]),
        orientation=np.array([[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0]]),
    )


def sample_mocap_frame() -> MocapFrame:
    return mocap_frame.fill_msg(MocapFrame(), sample_pose_frame(), "world")


SAMPLES = [
    sample_swarm_state,
    sample_plan_round,
    sample_stimulus,
    sample_stimulus_round,
    sample_status,
    sample_event,
    sample_mocap_frame,
]


@pytest.mark.parametrize("make", SAMPLES, ids=lambda f: f.__name__)
def test_rclpy_round_trip(make):
    msg = make()
    back = deserialize_message(serialize_message(msg), type(msg))
    assert back == msg


@pytest.mark.parametrize("make", SAMPLES, ids=lambda f: f.__name__)
def test_independent_reader_decodes_rclpy_bytes(make, typestore):
    msg = make()
    type_name = f"cyborg_msgs/msg/{type(msg).__name__}"
    decoded = typestore.deserialize_cdr(bytes(serialize_message(msg)), type_name)
    assert plain(decoded) == plain(msg)
    # and rosbags' own encoding reads back in rclpy
    assert deserialize_message(bytes(typestore.serialize_cdr(decoded, type_name)), type(msg)) == msg


def plain(v):
    """A message of either library as nested dicts and lists of Python numbers."""
    if hasattr(v, "get_fields_and_field_types"):  # rclpy
        return {f: plain(getattr(v, f)) for f in v.get_fields_and_field_types()}
    if dataclasses.is_dataclass(v):  # rosbags
        return {
            f.name: plain(getattr(v, f.name))
            for f in dataclasses.fields(v)
            if f.name != "__msgtype__" and not f.name.isupper()
        }  # constants are fields there
    if isinstance(v, (str, bytes)):
        return v
    if hasattr(v, "__len__"):
        return [plain(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    return float(v)


def test_swarm_arrays_round_trip_through_message():
    msg = sample_swarm_state()
    s = from_msg(deserialize_message(serialize_message(msg), SwarmState))
    assert s.stamp == pytest.approx(12.25)
    assert s.id.tolist() == [0, 1, 2, 3, 7]
    assert s.tracked.tolist() == [True, True, False, True, True]
    assert s.positions[4].tolist() == [1.75, -1.75]
    assert s.index_of(7) == 4 and s.index_of(99) is None
    assert s.rows_of([7, 99, 0, 7]).tolist() == [4, -1, 0, 4]


def test_rows_of_an_empty_state_or_a_repeated_id_are_defined():
    assert SwarmArrays.empty(0).rows_of([3, 4]).tolist() == [-1, -1]
    twice = SwarmArrays.empty(3)
    twice.id[:] = [5, 6, 5]
    assert twice.rows_of([5]).tolist() == [0] and twice.index_of(5) == 0


def test_swarm_state_with_unequal_arrays_is_refused():
    msg = sample_swarm_state()
    msg.x = msg.x[:-1]
    with pytest.raises(ValueError, match=r"unequal length.*x"):
        from_msg(msg)


def test_a_plan_round_round_trips_through_its_message():
    msg = deserialize_message(serialize_message(sample_plan_round()), PlanRoundMsg)
    assert plan_round.from_msg(msg) == sample_round()
    assert msg.header.stamp.sec == 3 and msg.header.stamp.nanosec == 500_000_000


def test_a_plan_rounds_targets_are_each_plans_cyborg_mode_and_target():
    assert sample_round().targets() == [(4, 2, (1.0, 2.0)), (7, 1, (0.0, 0.0)), (19, 0, (0.0, 0.0))]


@pytest.mark.parametrize("field", ["mode", "target_y", "desired_vx"])
def test_a_plan_round_with_unequal_arrays_is_refused(field):
    msg = sample_plan_round()
    setattr(msg, field, getattr(msg, field)[:-1])
    with pytest.raises(ValueError, match=f"unequal length.*{field}"):
        plan_round.from_msg(msg)


def test_a_stimulus_round_round_trips_its_pulses():
    msg = deserialize_message(serialize_message(sample_stimulus_round()), StimulusRound)
    assert round_from_msg(msg) == (SAMPLE_PULSES, [])  # values exact in float32
    assert msg.header.stamp.sec == 8 and msg.header.frame_id == "world"


def test_a_stimulus_round_refuses_a_bad_pulse_and_keeps_the_rest():
    msg = sample_stimulus_round()
    msg.amplitude[1] = math.nan
    assert round_from_msg(msg) == ([SAMPLE_PULSES[0]], ["cyborg 3: non-finite amplitude"])
    msg = sample_stimulus_round()
    msg.kind[0] = 7
    assert round_from_msg(msg) == ([SAMPLE_PULSES[1]], ["cyborg 19: unknown stimulus kind 7"])
    msg.speed = msg.speed[:1]
    with pytest.raises(ValueError, match=r"unequal length.*speed"):
        round_from_msg(msg)


def test_pose_frame_round_trips_through_its_message():
    sent = sample_pose_frame()
    got = mocap_frame.from_msg(
        deserialize_message(serialize_message(sample_mocap_frame()), MocapFrame)
    )
    assert got.stamp == pytest.approx(sent.stamp, abs=1e-9) and got.frame_number == 701
    assert got.body_names == sent.body_names and len(got) == 2
    assert np.array_equal(got.position, sent.position)
    assert np.array_equal(got.orientation, sent.orientation)


def test_mocap_frame_whose_arrays_do_not_match_its_bodies_is_refused():
    msg = sample_mocap_frame()
    msg.orientation = msg.orientation[:-1]
    with pytest.raises(ValueError, match="2 bodies needs 6 position and 8 orientation"):
        mocap_frame.from_msg(msg)
