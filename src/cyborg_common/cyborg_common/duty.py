"""Stimulated time in a sliding window: the duty cycle that both the tracker and the radio's
safety layer limit (pure Python).
"""

from __future__ import annotations

from collections import deque


class DutyWindow:
    """The pulse intervals of one cyborg within the last ``window`` seconds."""

    def __init__(self, window: float):
        self.window = window  # s
        self._pulses: deque[tuple[float, float]] = deque()  # (start s, duration s)

    def add(self, start: float, duration: float) -> None:
        """A pulse from ``start`` for ``duration`` s."""
        self._pulses.append((start, duration))

    def used(self, now: float) -> float:
        """Stimulated s from ``now - window`` on, counting the rest of pulses still running."""
        start = now - self.window
        while self._pulses and self._pulses[0][0] + self._pulses[0][1] <= start:
            self._pulses.popleft()
        return sum(t + d - max(t, start) for t, d in self._pulses)
