"""cyborg_common.arena_frame: mocap poses mapped into the arena frame (offset, yaw, Y up)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cyborg_common.arena_frame import ArenaFrame, arena_frame_from_values, goal_refusal
from cyborg_common.swarm import DEFAULTS as SWARM_DEFAULTS

FIELD = (0.0, 3.5, 0.0, 3.5)


def yaw_of(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q.T
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def z_up(yaw: float) -> np.ndarray:
    return np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def test_the_default_frame_is_the_mocaps_and_maps_nothing():
    frame = arena_frame_from_values(SWARM_DEFAULTS.load())
    assert frame.identity and frame.bounds == FIELD
    p, q = np.array([[1.0, 2.0, 0.02]]), np.array([z_up(0.4)])
    assert frame.from_mocap(p, q)[0] is p


def test_an_offset_and_a_quarter_turn_map_known_poses():
    # the arena's corner at (10, 5) in the mocap's floor plan, its x axis along the mocap's y
    frame = ArenaFrame(FIELD, (10.0, 5.0, 0.1), math.pi / 2, "z", "arena")
    mocap = np.array([[10.0, 5.0, 0.1], [10.0, 6.0, 0.12], [8.0, 5.5, 0.1]])
    headings = np.array([z_up(math.pi / 2), z_up(math.pi), z_up(0.0)])
    position, orientation = frame.from_mocap(mocap, headings)
    np.testing.assert_allclose(position, [[0, 0, 0], [1, 0, 0.02], [0.5, 2, 0]], atol=1e-12)
    # headings turn with the frame: facing the mocap's +y is facing the arena's +x
    np.testing.assert_allclose(yaw_of(orientation), [0.0, math.pi / 2, -math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(orientation, axis=1), 1.0)


def test_a_y_up_system_is_levelled_then_placed():
    # OptiTrack: y up, the floor plan in x and z (z toward the viewer: arena y is mocap -z)
    frame = ArenaFrame(FIELD, (1.0, 0.0, 2.0), 0.0, "y", "arena")
    mocap = np.array([[2.0, 0.05, 1.0], [1.0, 0.0, -1.0]])
    # a body turned by a about the mocap's up (y) axis: a quaternion about y
    a = 0.3
    about_up = np.array([0.0, math.sin(a / 2), 0.0, math.cos(a / 2)])
    identity = np.array([0.0, 0.0, 0.0, 1.0])
    position, orientation = frame.from_mocap(mocap, np.array([about_up, identity]))
    np.testing.assert_allclose(position, [[1.0, 1.0, 0.05], [0.0, 3.0, 0.0]], atol=1e-12)
    # turned counter-clockwise about y seen from above (from +y) is counter-clockwise about z
    np.testing.assert_allclose(yaw_of(orientation), [a, 0.0], atol=1e-12)


def test_contains_the_field_and_a_margin():
    frame = ArenaFrame(FIELD, (0.0, 0.0, 0.0), 0.0, "z", "arena")
    x, y = np.array([0.0, 3.5, 3.55, -0.2, 1e308]), np.array([0.0, 3.5, 1.0, 1.0, 1.0])
    assert frame.contains(x, y).tolist() == [True, True, False, False, False]
    assert frame.contains(x, y, margin=0.1).tolist() == [True, True, True, False, False]
    assert not frame.contains(math.nan, 1.0)


@pytest.mark.parametrize(
    "change, name",
    [
        ({"arena_frame.bounds": [1.0, 0.0, 0.0, 1.0]}, "arena_frame.bounds"),
        ({"arena_frame.origin": [0.0, math.nan, 0.0]}, "arena_frame.origin"),
        ({"arena_frame.up": "x"}, "arena_frame.up"),
        ({"arena_frame.yaw": math.inf}, "arena_frame.yaw"),
    ],
)
def test_bad_values_are_refused_by_name(change, name):
    with pytest.raises(ValueError, match=name):
        arena_frame_from_values({**SWARM_DEFAULTS.load(), **change})


def test_a_goal_is_taken_on_the_field_in_the_arena_frame_only():
    frame = ArenaFrame(FIELD, (1.0, 0.0, 0.0), 0.0, "z", "lab_field")
    assert goal_refusal(frame, 1.0, 2.0) is None  # no frame named: the arena's
    assert goal_refusal(frame, 1.0, 2.0, "lab_field") is None
    refusal = goal_refusal(frame, 1.0, 2.0, "world")  # the mocap's: 1 m off once placed
    assert refusal is not None and "arena frame 'lab_field'" in refusal
    assert "outside the field" in (goal_refusal(frame, 1.0, 3.6, "lab_field") or "")
    assert "not finite" in (goal_refusal(frame, math.nan, 1.0) or "")
    with pytest.raises(ValueError, match=r"arena_frame.name"):
        arena_frame_from_values({**SWARM_DEFAULTS.load(), "arena_frame.name": "/arena"})
