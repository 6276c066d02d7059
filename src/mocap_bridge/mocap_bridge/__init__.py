"""Motion capture to swarm state.

- :mod:`mocap_bridge.estimator`: pose checks, heading, velocity, tracking loss (pure).
- :mod:`mocap_bridge.kernel`: the rule it applies to each pose, compiled by numba.
- :mod:`mocap_bridge.node`: subscribes one PoseStamped topic per body, publishes /swarm/state
  and /diagnostics.
"""
