"""The simulated arena: insects, terrain, contacts, emulated mocap, simulated radio base station.

- :mod:`arena_sim.engine`: the headless engine (no rclpy); batch runs and tests drive it.
- :mod:`arena_sim.model`: the insect model's parameters and the individuals drawn from them.
- :mod:`arena_sim.model_space`: each parameter's range and its reason (config/model_space.yaml).
- :mod:`arena_sim.arena`: walls, rocks, hills, sand, start and goal from config/arenas/.
- :mod:`arena_sim.mocap`: emulated motion capture (noise, occlusions).
- :mod:`arena_sim.base_station`: the simulated radio base station (cyborg_common.radio_protocol).
- :mod:`arena_sim.node`: the rclpy node.
"""
