"""swarm_bag's helpers for its nodes that import rclpy: topic discovery (:mod:`.discovery`)."""
