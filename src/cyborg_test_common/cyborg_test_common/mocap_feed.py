"""A vrpn-style mocap feed for graph tests: a PoseStamped per body at 100 Hz, stamped on the
test's wall clock, in phase (one stamp a frame) or out of phase (each body at its own time in the
period, as many drivers send them), with silence, one-off bad messages and stamp offsets to
inject."""

from __future__ import annotations

import math
import threading
import time

from geometry_msgs.msg import PoseStamped

from cyborg_common.ros.qos import MOCAP
from cyborg_common.stamps import to_parts

N = 20  # bodies, cyborg00 .. cyborg19
PERIOD_S = 0.01  # 100 Hz


def truth(k: int, t: float) -> tuple[float, float, float]:
    """Body k walks along +x at 1 cm/s per id step, facing 0.1 k rad."""
    return 0.5 + 0.1 * k + 0.01 * (k + 1) * t, 0.5 + 0.1 * k, 0.1 * k


class MocapFeed:
    """Publishes PoseStamped for every body at 100 Hz (stamps on the test's clock) on its own
    thread; ``out_of_phase``: the bodies one after another across the period, each stamped when
    it is sent."""

    def __init__(
        self,
        probe,
        pattern: str = "/mocap/{body}/pose",
        frame_id: str = "world",
        body_name_format: str = "cyborg{id:02d}",
        out_of_phase: bool = False,
    ):
        self.frame_id = frame_id
        self.out_of_phase = out_of_phase
        self.pubs = [
            probe.publisher(pattern.format(body=body_name_format.format(id=k)), PoseStamped, MOCAP)
            for k in range(N)
        ]
        self.silent: set[int] = set()
        self.bad: dict[int, PoseStamped] = {}  # one message to send instead of a body's next pose
        self.stamp_offset: dict[int, float] = {}  # s added to a body's stamps (a mocap clock fault)
        self.t0 = time.time()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        spacing = PERIOD_S / N if self.out_of_phase else 0.0  # s between two bodies' sends
        while not self._stop.wait(0.0 if spacing else PERIOD_S):
            begun = time.time()
            for k, pub in enumerate(self.pubs):
                if spacing:
                    time.sleep(max(0.0, begun + k * spacing - time.time()))
                if k in self.silent:
                    continue
                msg = self.bad.pop(k, None) or self.pose(k, time.time() if spacing else begun)
                pub.publish(msg)
            if spacing:
                time.sleep(max(0.0, begun + PERIOD_S - time.time()))

    def pose(self, k: int, now: float) -> PoseStamped:
        x, y, yaw = truth(k, now - self.t0)
        msg = PoseStamped()
        msg.header.frame_id = self.frame_id
        stamp = now + self.stamp_offset.get(k, 0.0)
        msg.header.stamp.sec, msg.header.stamp.nanosec = to_parts(stamp)
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        return msg

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
