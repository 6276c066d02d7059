"""Helpers every node of the cyborg swarm graph shares; only :mod:`cyborg_common.ros` imports
rclpy (besides the operator executables, :mod:`.operator_tools` and :mod:`.topic_check`).

- :mod:`cyborg_common.swarm`: the swarm definition (bodies, ids, roles); pure Python.
- :mod:`cyborg_common.swarm_state`: SwarmState messages to and from numpy arrays; no rclpy.
- :mod:`cyborg_common.parameter`: parameter facts (description, check, config name), pure.
- :mod:`cyborg_common.cli`: how the executables that are not nodes end (messages, exit codes).
- :mod:`cyborg_common.radio_protocol`: the backpacks' radio wire protocol (driver and simulated
  base station); pure Python.
- :mod:`cyborg_common.interfaces`: generated message classes by type name.
- :mod:`cyborg_common.ros`: for nodes: parameters declared on them with defaults from
  ``config/`` (``node_parameters``), the runner that shuts them down cleanly on SIGINT and
  SIGTERM (``node_main``), their heartbeat (``heartbeat``), each topic's QoS profile (``qos``).
"""
