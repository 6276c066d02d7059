"""cyborg_common's helpers for nodes, the only part of the package that imports rclpy: QoS
profiles (:mod:`.qos`), parameters declared from their specs (:mod:`.node_parameters`), the
executables' main loop (:mod:`.node_main`) and the heartbeat on /diagnostics (:mod:`.heartbeat`)."""
