"""Onboard localisation: each cyborg's pose from its own IMU and UWB ranges.

- :mod:`onboard_localiser.localiser`: one EKF per cyborg, fixes by robust least squares (pure).
- :mod:`onboard_localiser.node`: subscribes imu/<body>, imu/step_speeds and uwb/ranges,
  publishes onboard/state (the swarm state layout) and /diagnostics.
"""
