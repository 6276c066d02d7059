"""The arena: walls, rocks, hills, sand, start and goal regions, read from ``config/arenas/*.yaml``.

Frame: x right, y up, metres, origin at the field's lower-left corner; walls enclose
[0, width] x [0, height]. Besides the pymunk geometry (built by the engine) the arena offers
two vectorised fields the insect model samples every step:

- a signed distance field to walls and rocks (m, negative inside a rock), rasterised once at
  ``grid_resolution`` with scipy's Euclidean distance transform, with its gradient (the
  outward normal); antennae feel obstacles through it;
- the terrain height of the hills (Gaussian bumps, m) and its slope, analytic.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from matplotlib.path import Path as PolygonPath
from scipy import ndimage

from cyborg_common.config import config_dir


def _point(v: list) -> tuple[float, float]:
    """A vertex of the YAML, [x, y] in m."""
    x, y = v
    return float(x), float(y)


def load_arena(name: str | Path) -> Arena:
    """The arena ``name`` names: ``random:SEED`` (:mod:`arena_sim.generate`), a name in
    config/arenas/ or a YAML path; ValueError if there is none."""
    from .generate import generate, is_generated  # generate builds on this module's Arena

    return generate(str(name)) if is_generated(str(name)) else Arena.load(arena_file(name))


def arena_file(name: str | Path) -> Path:
    """An arena by name (a file in config/arenas/) or by path to a YAML file."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml") and path.exists():
        return path
    candidate = config_dir() / "arenas" / f"{name}.yaml"
    if candidate.exists():
        return candidate
    known = ", ".join(sorted(p.stem for p in (config_dir() / "arenas").glob("*.yaml")))
    raise ValueError(
        f"arena {str(name)!r} is neither a YAML file nor one of config/arenas/: {known}"
    )


@dataclass(frozen=True)
class Hill:
    """A hill: a Gaussian bump of the terrain."""

    center: tuple[float, float]  # m
    height: float  # m
    sigma: float  # m, width of the Gaussian bump


@dataclass(frozen=True)
class Region:
    """A patch of ground (e.g. loose sand) that scales walking speed and turning noise."""

    polygon: tuple[tuple[float, float], ...]
    speed_scale: float
    turn_scale: float


@dataclass
class Arena:
    """One field: its size, walls, rocks, hills, ground, start and goal regions."""

    name: str
    width: float  # m
    height: float  # m
    start_center: tuple[float, float]  # m
    start_size: tuple[float, float]  # m, a rectangle the insects start in
    goal_center: tuple[float, float]  # m
    goal_radius: float  # m
    ground_speed_scale: float = 1.0
    ground_turn_scale: float = 1.0
    rocks: list[tuple[tuple[float, float], ...]] = field(default_factory=list)
    hills: list[Hill] = field(default_factory=list)
    regions: list[Region] = field(default_factory=list)
    grid_resolution: float = 0.01  # m

    def __post_init__(self) -> None:
        if not (self.width > 0 and self.height > 0):
            raise ValueError("arena size must be positive")
        for name, (cx, cy) in (("start", self.start_center), ("goal", self.goal_center)):
            if not (0 < cx < self.width and 0 < cy < self.height):
                raise ValueError(f"{name} region centre {cx, cy} is outside the arena")
        for rock in self.rocks:
            if len(rock) < 3:
                raise ValueError("a rock needs at least 3 vertices")
        self._build_fields()

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """m, (x_min, x_max, y_min, y_max) of the field: what mocap_bridge's arena_bounds should
        be."""
        return (0.0, self.width, 0.0, self.height)

    # --- loading --------------------------------------------------------------------------------

    @classmethod
    def load(cls, path: str | Path) -> Arena:
        """The arena a YAML file of ``config/arenas/`` describes; ValueError naming what is
        wrong."""
        path = Path(path)
        try:
            doc = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError) as exc:
            raise ValueError(f"cannot read arena {path}: {exc}") from None
        try:
            ground = doc.get("ground", {})
            return cls(
                name=doc.get("name", path.stem),
                width=float(doc["size"][0]),
                height=float(doc["size"][1]),
                start_center=tuple(doc["start"]["center"]),
                start_size=tuple(doc["start"]["size"]),
                goal_center=tuple(doc["goal"]["center"]),
                goal_radius=float(doc["goal"]["radius"]),
                ground_speed_scale=float(ground.get("speed_scale", 1.0)),
                ground_turn_scale=float(ground.get("turn_scale", 1.0)),
                rocks=[tuple(_point(v) for v in r) for r in doc.get("rocks", [])],
                hills=[
                    Hill(tuple(h["center"]), float(h["height"]), float(h["sigma"]))
                    for h in doc.get("hills", [])
                ],
                regions=[
                    Region(
                        tuple(_point(v) for v in r["polygon"]),
                        float(r.get("speed_scale", 1.0)),
                        float(r.get("turn_scale", 1.0)),
                    )
                    for r in doc.get("regions", [])
                ],
                grid_resolution=float(doc.get("grid_resolution", 0.01)),
            )
        except (KeyError, TypeError, IndexError) as exc:
            raise ValueError(f"arena {path} is missing or misformats {exc}") from None

    def to_yaml(self, path: str | Path) -> Path:
        """Write the arena as :meth:`load` reads it (for a node in another process); the path."""
        doc = {
            "name": self.name,
            "size": [self.width, self.height],
            "start": {"center": list(self.start_center), "size": list(self.start_size)},
            "goal": {"center": list(self.goal_center), "radius": self.goal_radius},
            "ground": {
                "speed_scale": self.ground_speed_scale,
                "turn_scale": self.ground_turn_scale,
            },
            "rocks": [[list(v) for v in r] for r in self.rocks],
            "hills": [
                {"center": list(h.center), "height": h.height, "sigma": h.sigma} for h in self.hills
            ],
            "regions": [
                {
                    "polygon": [list(v) for v in r.polygon],
                    "speed_scale": r.speed_scale,
                    "turn_scale": r.turn_scale,
                }
                for r in self.regions
            ],
            "grid_resolution": self.grid_resolution,
        }
        path = Path(path)
        path.write_text(yaml.safe_dump(doc))
        return path

    def scaled(self, factor: float, grid_resolution: float | None = None) -> Arena:
        """The same layout ``factor`` times larger (hill heights kept), for larger swarms at the
        same density: n insects want ``factor = sqrt(n / 20)`` of the paper's field.
        """
        f = factor
        return Arena(
            name=f"{self.name}x{f:.2f}",
            width=self.width * f,
            height=self.height * f,
            start_center=(self.start_center[0] * f, self.start_center[1] * f),
            start_size=(self.start_size[0] * f, self.start_size[1] * f),
            goal_center=(self.goal_center[0] * f, self.goal_center[1] * f),
            goal_radius=self.goal_radius * f,
            ground_speed_scale=self.ground_speed_scale,
            ground_turn_scale=self.ground_turn_scale,
            rocks=[tuple((x * f, y * f) for x, y in r) for r in self.rocks],
            hills=[
                Hill((h.center[0] * f, h.center[1] * f), h.height, h.sigma * f) for h in self.hills
            ],
            regions=[
                Region(tuple((x * f, y * f) for x, y in r.polygon), r.speed_scale, r.turn_scale)
                for r in self.regions
            ],
            grid_resolution=grid_resolution or self.grid_resolution,
        )

    # --- fields ---------------------------------------------------------------------------------

    def _build_fields(self) -> None:
        r = self.grid_resolution
        self._margin = 0.1
        xs = np.arange(-self._margin, self.width + self._margin + r / 2, r)
        ys = np.arange(-self._margin, self.height + self._margin + r / 2, r)
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        points = np.column_stack((gx.ravel(), gy.ravel()))
        rock = np.zeros(gx.shape, dtype=bool)
        for polygon in self.rocks:
            rock |= PolygonPath(polygon).contains_points(points).reshape(gx.shape)
        solid = rock | ~((gx > 0) & (gx < self.width) & (gy > 0) & (gy < self.height))
        self._sdf = self._signed_distance(solid)
        self._rock_sdf = self._signed_distance(rock) if self.rocks else np.full(gx.shape, np.inf)
        gxd, gyd = np.gradient(self._sdf, r)
        norm = np.hypot(gxd, gyd)
        norm[norm == 0] = 1.0
        self._normal = np.stack((gxd / norm, gyd / norm), axis=-1)
        self._origin = np.array([-self._margin, -self._margin])
        self._shape = np.array(gx.shape)
        self._region_paths = [(PolygonPath(reg.polygon), reg) for reg in self.regions]

    def _signed_distance(self, solid: np.ndarray) -> np.ndarray:
        r = self.grid_resolution
        return np.where(
            solid,
            -ndimage.distance_transform_edt(solid) * r,
            ndimage.distance_transform_edt(~solid) * r,
        )

    def _cells(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        idx = np.rint((p - self._origin) / self.grid_resolution).astype(int)
        np.maximum(idx, 0, out=idx)
        np.minimum(idx, self._shape - 1, out=idx)
        return idx[:, 0], idx[:, 1]

    def obstacle_distance(self, p: np.ndarray) -> np.ndarray:
        """(n,) signed distance (m) from points (n, 2) to the nearest wall or rock."""
        i, j = self._cells(p)
        return self._sdf[i, j]

    def rock_distance(self, p: np.ndarray) -> np.ndarray:
        """(n,) signed distance (m) to the nearest rock (inf without rocks)."""
        i, j = self._cells(p)
        return self._rock_sdf[i, j]

    def obstacle_normal(self, p: np.ndarray) -> np.ndarray:
        """(n, 2) unit vectors pointing away from the nearest obstacle."""
        i, j = self._cells(p)
        return self._normal[i, j]

    def terrain(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n,) ground height (m) from the hills and (n, 2) its gradient (rise per run)."""
        h = np.zeros(len(p))
        g = np.zeros((len(p), 2))
        for hill in self.hills:
            d = p - hill.center
            bump = hill.height * np.exp(-(d[:, 0] ** 2 + d[:, 1] ** 2) / (2 * hill.sigma**2))
            h += bump
            g -= (bump / hill.sigma**2)[:, None] * d
        return h, g

    def ground_scales(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(speed scale, turning-noise scale) per point: the ground, or the last region containing
        it."""
        speed = np.full(len(p), self.ground_speed_scale)
        turn = np.full(len(p), self.ground_turn_scale)
        for path, reg in self._region_paths:
            inside = path.contains_points(p)
            speed[inside], turn[inside] = reg.speed_scale, reg.turn_scale
        return speed, turn

    def in_goal(self, p: np.ndarray) -> np.ndarray:
        """Which of the points ``p`` (m, shape (n, 2)) lie in the goal region."""
        return (
            np.hypot(p[:, 0] - self.goal_center[0], p[:, 1] - self.goal_center[1])
            <= self.goal_radius
        )

    def start_positions(self, n: int, rng: np.random.Generator, spacing: float) -> np.ndarray:
        """N points in the start rectangle, at least ``spacing`` apart and clear of rocks: random
        cells of a grid of pitch 1.25 ``spacing``, each point jittered within its cell.
        """
        pitch = 1.25 * spacing
        cx, cy = self.start_center
        w, h = self.start_size
        nx, ny = int(w // pitch), int(h // pitch)
        ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
        centres = np.column_stack(
            (cx - w / 2 + (ix.ravel() + 0.5) * pitch, cy - h / 2 + (iy.ravel() + 0.5) * pitch)
        )
        centres = centres[self.obstacle_distance(centres) >= spacing]
        if len(centres) < n:
            raise ValueError(
                f"the start region of {self.name} holds {len(centres)} insects {spacing} m apart, "
                f"not {n}"
            )
        chosen = centres[rng.choice(len(centres), size=n, replace=False)]
        return chosen + rng.uniform(-0.1, 0.1, size=(n, 2)) * spacing
