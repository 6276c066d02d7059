# Written by `python -m swarm_experiment.launch_files` from graph.py: do not edit.
/**:
  ros__parameters:
    swarm.size: 20
    arena_frame.bounds:
    - 0.0
    - 3.5
    - 0.0
    - 3.5
    arena_frame.origin:
    - 0.0
    - 0.0
    - 0.0
    arena_frame.yaw: 0.0
    arena_frame.up: z
