# live_view (swarm_bag): the running graph served to Foxglove (foxglove-sdk WebSocket server).
#   scripts/sim_run.sh --live, scripts/real_run.sh --live, or by hand:
#   scripts/ros2_run.sh swarm_bag live_view
live_view:
  ros__parameters:
    host: 127.0.0.1           # loopback: the lab's network sees nothing unless told (e.g. 0.0.0.0)
    port: 8765                # Foxglove's default: open ws://localhost:8765 in Foxglove
    metrics_rate: 10.0        # Hz, /swarm/live_metrics
    discovery_period: 0.5     # s between looks for new topics
    goal_rate: 2.0            # Hz, the most client goals forwarded (the latest of a burst wins)
    diagnostics_rate: 1.0     # Hz, the live view's counters on /diagnostics
    service_timeout: 5.0      # s a forwarded e-stop call may take
    allow_remote_control: false  # beyond loopback, clients may engage the e-stop only (true: release it, set goals)
