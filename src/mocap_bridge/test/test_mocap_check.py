"""mocap_bridge.check's verdict on a feed: accepted, dead, or dropped and why (pure)."""

from __future__ import annotations

from mocap_bridge.check import unseen_leader, verdict
from mocap_bridge.estimator import Rejection

TOPIC = "/vrpn_mocap/cyborg00/pose"


def judge(accepted: int, rejected=None, frame_ids=None):
    return verdict(TOPIC, accepted, rejected or {}, frame_ids or {}, "world", 2.0, 50.0, 10.0)


def test_accepted_fast_enough_is_live():
    assert judge(200) == (True, f"OK   {TOPIC}: the leader's poses accepted at 100.0 Hz")
    assert judge(60) == (False, f"SLOW {TOPIC}: the leader's poses at 30.0 Hz (need >= 50 Hz)")


def test_nothing_is_dead_after_the_time_it_waited():
    assert judge(0) == (False, f"DEAD {TOPIC}: no pose of the leader in 10 s")
    unseen = "the bodies on /mocap/frame: RigidBody1"
    live, message = verdict(TOPIC, 0, {}, {}, "world", 2.0, 50.0, 10.0, unseen)
    assert not live and message == f"DEAD {TOPIC}: no pose of the leader in 10 s; {unseen}"


EXPECTED = [f"cyborg{k:02d}" for k in range(20)]


def test_a_missing_leader_is_told_with_the_bodies_seen_the_names_expected_and_the_closest():
    seen = ["roach00", "roach01", "RigidBody1"]
    text = unseen_leader("cyborg00", EXPECTED, "cyborg{id:02d}", seen, "in /mocap/frame")
    assert text.startswith("the bodies in /mocap/frame: RigidBody1, roach00, roach01; ")
    assert "expected cyborg00, cyborg01" in text and "and 12 more" in text  # 8 of 20 shown
    assert "(swarm.body_name_format 'cyborg{id:02d}')" in text
    assert text.endswith("; closest to cyborg00: roach00")
    nothing = unseen_leader("cyborg00", EXPECTED, "cyborg{id:02d}", [], "in /mocap/frame")
    assert nothing.startswith("no body at all in /mocap/frame; expected cyborg00")


def test_another_frame_is_named_with_where_to_set_it():
    live, message = judge(0, {Rejection.WRONG_FRAME: 200}, {"map": 200})
    assert not live and "200 of 200" in message and "frame_id 'map'" in message
    assert "the bridge takes 'world'" in message


def test_the_commonest_reason_is_given_and_an_arena_placed_wrong_says_where_to_look():
    live, message = judge(10, {Rejection.OUTSIDE_ARENA: 150, Rejection.JUMP: 40})
    assert not live and "150 of 200" in message and "arena_frame" in message
