"""Recording and playback of swarm runs as rosbag2 bags.

- :mod:`swarm_bag.bag`: read any rosbag2 bag (MCAP or SQLite, metadata 4 to 9) or a lone .mcap
  (pure).
- :mod:`swarm_bag.writer`: write a rosbag2 MCAP bag, split by duration (pure).
- :mod:`swarm_bag.recorder`, :mod:`swarm_bag.player`, :mod:`swarm_bag.info`: the executables
  ``record``, ``play`` and ``info``.

Metrics, reports and batches of runs are in ``swarm_experiment``.
"""
