"""The swarm definition: how many cyborgs, their ids, mocap body names and roles.

One definition serves every node; it comes from the ``swarm.*`` parameters of
``config/swarm.yaml``. Ids are 0 .. size-1; the body name of cyborg ``i`` is
``body_name_format.format(id=i)`` (``cyborg00`` ... ``cyborg19`` by default).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from .config import Defaults
from .contract import Role

DEFAULTS = Defaults("swarm.yaml", "/**")  # every node's: the swarm.* parameters


@dataclass(frozen=True)
class SwarmDefinition:
    """How many cyborgs, which one leads, and their mocap body names."""

    size: int
    leader_id: int = 0
    body_name_format: str = "cyborg{id:02d}"
    uwb_anchors: tuple[float, ...] = ()  # m, x0 y0 x1 y1 ... of the fixed UWB anchors

    def __post_init__(self) -> None:
        if len(self.uwb_anchors) % 2 or not all(map(math.isfinite, self.uwb_anchors)):
            raise ValueError(
                f"swarm.uwb_anchors must be finite x y pairs (m), got {list(self.uwb_anchors)}"
            )
        if self.size < 1:
            raise ValueError(f"swarm.size must be at least 1, got {self.size}")
        if not 0 <= self.leader_id < self.size:
            raise ValueError(
                f"swarm.leader_id must be in [0, {self.size - 1}], got {self.leader_id}"
            )
        try:
            names = [self.body_name_format.format(id=i) for i in range(self.size)]
        except (KeyError, IndexError, ValueError) as exc:
            raise ValueError(
                f"swarm.body_name_format {self.body_name_format!r} must format with {{id}}: {exc}"
            ) from None
        if len(set(names)) != self.size:
            raise ValueError(
                f"swarm.body_name_format {self.body_name_format!r} gives duplicate names"
            )
        if any(not n or "/" in n or " " in n for n in names):
            raise ValueError(
                f"swarm.body_name_format {self.body_name_format!r} gives names unfit for topics"
            )

    @property
    def anchors(self) -> list[tuple[float, float]]:
        """m: each fixed UWB anchor's position (x, y) in the arena frame."""
        a = self.uwb_anchors
        return [(float(a[k]), float(a[k + 1])) for k in range(0, len(a), 2)]

    @property
    def ids(self) -> range:
        """Every cyborg's id, 0 .. size-1."""
        return range(self.size)

    @cached_property
    def bodies(self) -> tuple[str, ...]:
        """The mocap body name of each cyborg, in id order (made once: hot paths ask for it)."""
        return tuple(self.body_name(i) for i in self.ids)

    def body_name(self, cyborg_id: int) -> str:
        """The mocap body name of one cyborg."""
        return self.body_name_format.format(id=cyborg_id)

    def role(self, cyborg_id: int) -> Role:
        """Leader or follower."""
        return Role.LEADER if cyborg_id == self.leader_id else Role.FOLLOWER

    @property
    def follower_ids(self) -> list[int]:
        """Every id but the leader's."""
        return [i for i in self.ids if i != self.leader_id]


def swarm_from_values(values: Mapping[str, Any]) -> SwarmDefinition:
    """The definition from the ``swarm.*`` parameter values; ValueError names a bad one."""
    return SwarmDefinition(
        size=values["swarm.size"],
        leader_id=values["swarm.leader_id"],
        body_name_format=values["swarm.body_name_format"],
        uwb_anchors=tuple(values["swarm.uwb_anchors"]),
    )
