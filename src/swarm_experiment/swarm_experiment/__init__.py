"""Experiments with the swarm graph.

- :mod:`swarm_experiment.graph`: the graph described once: which nodes, their parameters, and
  the order they start in.
- :mod:`swarm_experiment.processes`: that graph run as node processes (the ROS transport).
- :mod:`swarm_experiment.headless`: the same graph's cores wired in one process (the batch's
  transport).
- :mod:`swarm_experiment.sim_run`, :mod:`~swarm_experiment.real_run`,
  :mod:`~swarm_experiment.replay`: the executables that run an experiment through the graph.
- :mod:`swarm_experiment.batch`: the batch command, over :mod:`~swarm_experiment.trials` (what
  to run), :mod:`~swarm_experiment.execution` (in this process, on Dask, or through the graph),
  :mod:`~swarm_experiment.summary` and :mod:`~swarm_experiment.rendering` (pages and figures).
- :mod:`swarm_experiment.metrics` (pure), :mod:`~swarm_experiment.report`,
  :mod:`~swarm_experiment.figures`: the measures of a run, for bags and batches alike.
- :mod:`swarm_experiment.monitor`: a running experiment's progress and its end.
"""
