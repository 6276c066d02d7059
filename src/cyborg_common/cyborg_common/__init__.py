"""Helpers every node of the cyborg swarm graph shares.

- :mod:`cyborg_common.swarm`: the swarm definition (bodies, ids, roles); pure Python.
- :mod:`cyborg_common.swarm_state`: SwarmState messages to and from numpy arrays; no rclpy.
- :mod:`cyborg_common.parameter`: parameter facts (description, check, config name), pure.
- :mod:`cyborg_common.node_parameters`: parameters declared on nodes, defaults from ``config/``.
- :mod:`cyborg_common.cli`: how the executables that are not nodes end (messages, exit codes).
- :mod:`cyborg_common.node_main`: the runner that shuts nodes down cleanly on SIGINT and SIGTERM.
- :mod:`cyborg_common.radio_protocol`: the backpacks' radio wire protocol (driver and simulated
  base station); pure Python.
- :mod:`cyborg_common.qos`: the QoS profile of each topic of the contract.
- :mod:`cyborg_common.interfaces`: generated message classes by type name.
"""
