"""Generated fields of the paper's kind, for trials on arenas nothing was shaped on.

``random:SEED`` draws, from its own seeded generator: a square field of 3 to 4 m of sand; the
start region on the left and the goal (radius 0.4 m, as the paper arena's) on the right; 3 to
10 convex rocks of 0.1 to 1.2 m across between them; 0 to 3 hills up to 0.15 m high whose flanks
stay at or below 16 degrees (a grade a free insect climbs on sand, ``behaviour.on_slope``). A
draw is kept only if no straight line joins the start and the goal centres (a rock is added on
that line until none does) and a free path of at least 0.25 m width joins them, checked on the
arena's own distance field; otherwise the next draw of the same generator is tried, so a seed
always gives the same field.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from scipy.spatial import ConvexHull

from .arena import Arena, Hill

__all__ = ["MIN_PATH_WIDTH", "PREFIX", "generate", "is_generated", "path_is_free"]

PREFIX = "random:"
MIN_PATH_WIDTH = 0.25  # m, the narrowest corridor a solvable field keeps between start and goal
SIZE = (3.0, 4.0)  # m
ROCKS, ROCK_SIZE = (3, 10), (0.1, 1.2)  # count, m across
HILLS, MAX_HILL_HEIGHT, MAX_FLANK_DEG = (0, 3), 0.15, 16.0
GOAL_RADIUS = 0.4  # m
GROUND = (0.85, 1.2)  # loose sand, as the paper arena: speed and turning-noise scales
ATTEMPTS = 200
GRID = 0.02  # m, the free-path check's cell


def is_generated(name: str) -> bool:
    """Whether ``name`` asks for a generated field (``random:SEED``)."""
    return str(name).startswith(PREFIX)


def generate(name: str) -> Arena:
    """The field ``random:SEED`` names; ValueError if the seed is not an integer."""
    try:
        seed = int(str(name)[len(PREFIX) :])
    except ValueError:
        raise ValueError(
            f"a generated arena is 'random:SEED' with an integer seed, not {name!r}"
        ) from None
    rng = np.random.default_rng(seed)
    for _ in range(ATTEMPTS):
        arena = _draw(rng, f"random_{seed}")
        if arena is not None:
            return arena
    raise ValueError(f"{name}: no solvable field in {ATTEMPTS} draws")  # pragma: no cover


def _draw(rng: np.random.Generator, name: str) -> Arena | None:
    size = float(rng.uniform(*SIZE))
    start = (0.5, float(rng.uniform(0.3, 0.7) * size))
    start_size = (0.25 * size, 0.4 * size)
    goal = (size - 0.5, float(rng.uniform(0.3, 0.7) * size))
    rocks: list[tuple[tuple[float, float], ...]] = []
    count = int(rng.integers(ROCKS[0], ROCKS[1] + 1))
    while len(rocks) < count:
        centre = (rng.uniform(0.25, 0.8) * size, rng.uniform(0.05, 0.95) * size)
        rock = _rock(rng, centre)
        if _clear_of_regions(rock, start, start_size, goal):
            rocks.append(rock)
    hills = [_hill(rng, size) for _ in range(rng.integers(HILLS[0], HILLS[1] + 1))]

    def build(r: list) -> Arena:
        return Arena(name, size, size, start, start_size, goal, GOAL_RADIUS, *GROUND, r, hills)

    arena = build(rocks)
    for _ in range(5):  # block the straight line with a rock on it
        if not _line_is_free(arena, start, goal):
            break
        a = rng.uniform(0.3, 0.7)
        on_line = (start[0] + a * (goal[0] - start[0]), start[1] + a * (goal[1] - start[1]))
        rock = _rock(rng, on_line)
        if len(rocks) < ROCKS[1] and _clear_of_regions(rock, start, start_size, goal):
            rocks.append(rock)
            arena = build(rocks)
    if _line_is_free(arena, start, goal) or not path_is_free(arena, start, goal):
        return None
    return arena


def _rock(rng: np.random.Generator, centre: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """A convex rock of ROCK_SIZE across (its longer axis), elongated up to 3:1, any angle."""
    across = rng.uniform(*ROCK_SIZE)
    a, b = across / 2, across / 2 / rng.uniform(1.0, 3.0)
    phi = rng.uniform(0, math.pi)
    t = np.sort(rng.uniform(0, 2 * math.pi, rng.integers(6, 10)))
    x, y = a * np.cos(t), b * np.sin(t)
    c, s = math.cos(phi), math.sin(phi)
    pts = np.column_stack((centre[0] + x * c - y * s, centre[1] + x * s + y * c))
    hull = pts[ConvexHull(pts).vertices]
    return tuple((float(px), float(py)) for px, py in hull)


def _hill(rng: np.random.Generator, size: float) -> Hill:
    height = float(rng.uniform(0.03, MAX_HILL_HEIGHT))
    # steepest flank of a Gaussian bump: height / sigma * e^-1/2
    sigma_min = height * math.exp(-0.5) / math.tan(math.radians(MAX_FLANK_DEG))
    sigma = float(rng.uniform(max(0.15, sigma_min), max(0.4, sigma_min)))
    centre = (float(rng.uniform(0.25, 0.8) * size), float(rng.uniform(0.1, 0.9) * size))
    return Hill(centre, height, sigma)


def _clear_of_regions(rock, start, start_size, goal) -> bool:
    """No vertex of the rock within the start rectangle or 0.1 m of the goal region."""
    pts = np.asarray(rock)
    in_start = (np.abs(pts[:, 0] - start[0]) <= start_size[0] / 2 + 0.05) & (
        np.abs(pts[:, 1] - start[1]) <= start_size[1] / 2 + 0.05
    )
    near_goal = np.hypot(pts[:, 0] - goal[0], pts[:, 1] - goal[1]) <= GOAL_RADIUS + 0.1
    centre_in = np.hypot(*(pts.mean(axis=0) - goal)) <= GOAL_RADIUS + 0.1
    return not (in_start.any() or near_goal.any() or centre_in)


def _line_is_free(arena: Arena, start, goal) -> bool:
    """Whether the straight line from the start to the goal centre misses every rock."""
    s = np.linspace(0.0, 1.0, 400)[:, None]
    line = np.asarray(start) + s * (np.asarray(goal) - np.asarray(start))
    return bool(np.min(arena.rock_distance(line)) > 0.02)


def path_is_free(arena: Arena, start, goal) -> bool:
    """Whether a corridor at least MIN_PATH_WIDTH wide joins the start and the goal centres: both
    in one connected region of cells at least half that width from any rock or wall."""
    xs = np.arange(GRID / 2, arena.width, GRID)
    ys = np.arange(GRID / 2, arena.height, GRID)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    clearance = arena.obstacle_distance(np.column_stack((gx.ravel(), gy.ravel())))
    free = (clearance >= MIN_PATH_WIDTH / 2).reshape(gx.shape)
    labels, _ = ndimage.label(free)

    def cell(p) -> int:
        return labels[min(int(p[0] / GRID), len(xs) - 1), min(int(p[1] / GRID), len(ys) - 1)]

    return bool(cell(start) and cell(start) == cell(goal))
