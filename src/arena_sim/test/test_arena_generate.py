"""Generated arenas: plausible fields of the paper's kind, always solvable, never a free line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from arena_sim.arena import Arena, load_arena
from arena_sim.generate import MIN_PATH_WIDTH, generate, path_is_free

SEEDS = range(1, 21)


@pytest.fixture(scope="module")
def fields() -> list[Arena]:
    return [generate(f"random:{seed}") for seed in SEEDS]


def across(rock) -> float:
    pts = np.asarray(rock)
    return float(max(np.hypot(*(a - b)) for a in pts for b in pts))


def is_convex(rock) -> bool:
    pts = np.asarray(rock)
    edges = np.roll(pts, -1, axis=0) - pts
    cross = (
        edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1]
        - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    )
    return bool(np.all(cross > 0) or np.all(cross < 0))


def test_a_seed_always_gives_the_same_field_and_seeds_differ():
    a, b = generate("random:7"), load_arena("random:7")
    assert a.rocks == b.rocks and a.hills == b.hills and a.width == b.width
    assert generate("random:8").rocks != a.rocks


def test_fields_are_of_the_papers_kind(fields):
    for f in fields:
        assert 3.0 <= f.width == f.height <= 4.0
        assert 3 <= len(f.rocks) <= 10 and all(is_convex(r) for r in f.rocks)
        assert all(0.05 <= across(r) <= 1.2 + 1e-6 for r in f.rocks)
        assert 0 <= len(f.hills) <= 3
        for h in f.hills:
            flank = math.degrees(math.atan(h.height / h.sigma * math.exp(-0.5)))
            assert h.height <= 0.15 and flank <= 16.0 + 1e-6
        assert f.start_center[0] < f.width / 3 < 2 * f.width / 3 < f.goal_center[0]


def test_no_straight_line_is_free_but_a_wide_enough_path_is(fields):
    for f in fields:
        s = np.linspace(0, 1, 400)[:, None]
        line = np.asarray(f.start_center) + s * (np.asarray(f.goal_center) - f.start_center)
        assert np.min(f.rock_distance(line)) <= 0.02, f.name
        assert path_is_free(f, f.start_center, f.goal_center), f.name


def test_the_free_path_check_sees_a_wall_and_a_gap_too_narrow():
    def field(gap: float) -> Arena:
        # a wall across the whole field but for a gap of ``gap`` m at its middle
        lo, hi = 1.75 - gap / 2, 1.75 + gap / 2
        rocks = [
            ((1.7, 0.0), (1.8, 0.0), (1.8, lo), (1.7, lo)),
            ((1.7, hi), (1.8, hi), (1.8, 3.5), (1.7, 3.5)),
        ]
        return Arena("wall", 3.5, 3.5, (0.5, 1.75), (0.5, 0.5), (3.0, 1.75), 0.4, rocks=rocks)

    assert path_is_free(field(0.5), (0.5, 1.75), (3.0, 1.75))
    assert not path_is_free(field(MIN_PATH_WIDTH - 0.08), (0.5, 1.75), (3.0, 1.75))


def test_a_bad_generated_name_is_a_clear_error():
    with pytest.raises(ValueError, match="random:SEED"):
        generate("random:seven")


@pytest.mark.parametrize("name", ["random:3", "paper"])
def test_an_arena_written_to_yaml_loads_back_the_same(tmp_path, name):
    arena = load_arena(name).scaled(1.5)
    back = Arena.load(arena.to_yaml(tmp_path / "field.yaml"))
    for field in ("name", "width", "start_center", "start_size", "goal_center", "goal_radius"):
        assert getattr(back, field) == pytest.approx(getattr(arena, field)), field
    assert back.rocks == arena.rocks and back.hills == arena.hills
    assert back.ground_speed_scale == arena.ground_speed_scale
