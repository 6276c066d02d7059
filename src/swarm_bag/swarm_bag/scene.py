"""The swarm as the live view draws it for Foxglove's 3D panel, from any run, real or simulated:
the field, the goal region, each cyborg as its estimate says (``/swarm/state``) and the line
from each steered cyborg to what its plan steers it toward (``/swarm/plans``).

No rclpy (:class:`cyborg_common.markers.Markers`; arena_sim's markers draw the simulator's truth
instead).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from cyborg_common.contract import Role
from cyborg_common.markers import FIELD_RGBA, FOLLOWER_RGBA, GOAL_RGBA, LEADER_RGBA, Markers
from cyborg_common.swarm_state import SwarmArrays

__all__ = ["SceneFactory"]

UNTRACKED_RGBA = (0.6, 0.6, 0.6, 0.5)  # at its last known pose
TARGET_RGBA = (0.9, 0.2, 0.2, 0.6)
CYBORG_LENGTH = 0.06  # m, an adult G. portentosa's body, for the arrow


class SceneFactory(Markers):
    """Builds the scene's MarkerArray in ``frame_id`` (the arena frame)."""

    def scene(
        self,
        state: SwarmArrays,
        bounds: tuple[float, float, float, float],
        goal: tuple[float, float, float] | None,
        targets: Mapping[int, tuple[float, float]],
    ):
        """The field ``bounds`` (m), the ``goal`` region (x, y, radius m) if known, each
        cyborg of ``state`` and the line to each cyborg's plan's target (``targets``: id ->
        x, y m, of steered cyborgs)."""
        M, P = self.Marker, self.Point
        out = self.MarkerArray()
        field = self.marker("field", 0, M.LINE_STRIP, FIELD_RGBA)
        field.scale.x = 0.02
        x0, x1, y0, y1 = bounds
        field.points = [P(x=x, y=y) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0))]
        out.markers.append(field)
        if goal is not None:
            region = self.marker("goal", 0, M.CYLINDER, GOAL_RGBA)
            region.pose.position.x, region.pose.position.y = goal[0], goal[1]
            region.scale.x = region.scale.y = 2 * goal[2]
            region.scale.z = 0.005
            out.markers.append(region)
        lines = self.marker("targets", 0, M.LINE_LIST, TARGET_RGBA)
        lines.scale.x = 0.005
        for k in range(len(state.id)):
            cid, x, y = int(state.id[k]), float(state.x[k]), float(state.y[k])
            rgba = (
                UNTRACKED_RGBA
                if not state.tracked[k]
                else LEADER_RGBA
                if state.role[k] == Role.LEADER
                else FOLLOWER_RGBA
            )
            arrow = self.marker("cyborgs", cid, M.ARROW, rgba)
            arrow.pose.position.x, arrow.pose.position.y = x, y
            yaw = float(state.heading[k])
            arrow.pose.orientation.z, arrow.pose.orientation.w = (
                math.sin(yaw / 2),
                math.cos(yaw / 2),
            )
            arrow.scale.x, arrow.scale.y, arrow.scale.z = CYBORG_LENGTH, 0.02, 0.02
            out.markers.append(arrow)
            if state.tracked[k] and cid in targets:
                tx, ty = targets[cid]
                lines.points += [P(x=x, y=y), P(x=float(tx), y=float(ty))]
        out.markers.append(lines)
        return out
