"""When poses that arrive one body at a time make a frame (pure).

A driver that publishes a PoseStamped per body (vrpn_mocap, the Vicon bridge) sends each body's
pose in its own message and, for many drivers, at its own time and stamp: the bodies' reports are
out of phase within a mocap period. A frame therefore cannot be told by a shared stamp. It is a
round instead: the poses since the last state. A state is due once every tracked body has
reported in the round. When a body reports a second time before the others have (its next frame
has begun while another's pose is late or lost), the round's state is due before that pose
enters the estimate, so no state skips a pose. Bodies in phase (one stamp a frame) give one state
a frame, as a MocapFrame does; bodies out of phase give one state a period, at the last body's
report.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .estimator import Rejection, SwarmEstimator

__all__ = ["PoseRounds"]


class PoseRounds:
    """The round of poses since the last state, over the bodies' rows (the estimator's); call
    :meth:`before` as a pose arrives and :meth:`after` once the estimator has taken it."""

    def __init__(self, bodies: int) -> None:
        self._reported = np.zeros(bodies, dtype=bool)

    def before(self, row: int) -> bool:
        """Whether the round's state is due before the body of ``row``'s new pose enters the
        estimate (it reported in this round already); the round then begins again."""
        due = bool(self._reported[row])
        if due:
            self._reported[:] = False
        return due

    def after(self, row: int, tracked: np.ndarray) -> bool:
        """Count the body of ``row``'s pose, taken; whether the round's state is due now: every
        body ``tracked`` ((n,) bool: tracked now) marks has reported. The round then begins
        again."""
        self._reported[row] = True
        due = not bool(np.any(tracked & ~self._reported))
        if due:
            self._reported[:] = False
        return due

    def add_pose(
        self,
        estimator: SwarmEstimator,
        body: str,
        stamp: float,
        receive_time: float,
        position: Sequence[float],
        orientation: Sequence[float],
        frame_id: str | None,
        state_due: Callable[[], None],
    ) -> Rejection | None:
        """``estimator.add_pose`` of one pose (its arguments) within the round: ``state_due()``
        is called for the round's state before the pose enters, when its body reported in the
        round already, and after, when the pose completes the round; why the pose was dropped,
        or None. What the node and a bag's reading of poses (swarm_experiment.mocap_states)
        both do."""
        row = estimator.row(body)
        if row is not None and self.before(row):
            state_due()
        reason = estimator.add_pose(body, stamp, receive_time, position, orientation, frame_id)
        if reason is None and row is not None and self.after(row, estimator.tracked(receive_time)):
            state_due()
        return reason
