"""mocap_bridge.check's verdict on a feed: accepted, dead, or dropped and why (pure)."""

from __future__ import annotations

from mocap_bridge.check import verdict
from mocap_bridge.estimator import Rejection

TOPIC = "/vrpn_mocap/cyborg00/pose"


def judge(accepted: int, rejected=None, frame_ids=None):
    return verdict(TOPIC, accepted, rejected or {}, frame_ids or {}, "world", 2.0, 50.0)


def test_accepted_fast_enough_is_live():
    assert judge(200) == (True, f"OK   {TOPIC}: the leader's poses accepted at 100.0 Hz")
    assert judge(60) == (False, f"SLOW {TOPIC}: the leader's poses at 30.0 Hz (need >= 50 Hz)")


def test_nothing_is_dead():
    assert judge(0) == (False, f"DEAD {TOPIC}: no pose of the leader in 2 s")


def test_another_frame_is_named_with_where_to_set_it():
    live, message = judge(0, {Rejection.WRONG_FRAME: 200}, {"map": 200})
    assert not live and "200 of 200" in message and "frame_id 'map'" in message
    assert "the bridge takes 'world'" in message


def test_the_commonest_reason_is_given_and_an_arena_placed_wrong_says_where_to_look():
    live, message = judge(10, {Rejection.OUTSIDE_ARENA: 150, Rejection.JUMP: 40})
    assert not live and "150 of 200" in message and "arena_frame" in message
