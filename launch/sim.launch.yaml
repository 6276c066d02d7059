# Written by `python -m swarm_experiment.launch_files` from graph.py: do not edit.
launch:
- arg:
    name: out
    default: sim_run
- node:
    pkg: swarm_bag
    exec: record
    name: recorder
    args: -a -o $(var out)/bag
    param:
    - name: use_sim_time
      value: true
- node:
    pkg: mocap_bridge
    exec: mocap_bridge
    name: mocap_bridge
    param:
    - name: use_sim_time
      value: true
    - name: swarm.size
      value: 20
    - name: arena_frame.bounds
      value:
      - 0.0
      - 3.5
      - 0.0
      - 3.5
    - name: arena_frame.origin
      value:
      - 0.0
      - 0.0
      - 0.0
    - name: arena_frame.yaw
      value: 0.0
    - name: arena_frame.up
      value: z
- node:
    pkg: tgi_planner
    exec: swarm_planners
    name: swarm_planners
    param:
    - name: use_sim_time
      value: true
    - name: swarm.size
      value: 20
    - name: arena_frame.bounds
      value:
      - 0.0
      - 3.5
      - 0.0
      - 3.5
    - name: arena_frame.origin
      value:
      - 0.0
      - 0.0
      - 0.0
    - name: arena_frame.yaw
      value: 0.0
    - name: arena_frame.up
      value: z
    - name: algorithm
      value: tgi
    - name: goal.position
      value:
      - 3.0
      - 1.75
    - name: goal.radius
      value: 0.4
- node:
    pkg: tgi_planner
    exec: leader_planner
    name: leader_planner
    param:
    - name: use_sim_time
      value: true
    - name: swarm.size
      value: 20
    - name: arena_frame.bounds
      value:
      - 0.0
      - 3.5
      - 0.0
      - 3.5
    - name: arena_frame.origin
      value:
      - 0.0
      - 0.0
      - 0.0
    - name: arena_frame.yaw
      value: 0.0
    - name: arena_frame.up
      value: z
    - name: goal.position
      value:
      - 3.0
      - 1.75
    - name: goal.radius
      value: 0.4
- node:
    pkg: stim_tracker
    exec: stim_tracker
    name: stim_tracker
    param:
    - name: use_sim_time
      value: true
    - name: swarm.size
      value: 20
    - name: arena_frame.bounds
      value:
      - 0.0
      - 3.5
      - 0.0
      - 3.5
    - name: arena_frame.origin
      value:
      - 0.0
      - 0.0
      - 0.0
    - name: arena_frame.yaw
      value: 0.0
    - name: arena_frame.up
      value: z
- node:
    pkg: backpack_radio
    exec: backpack_radio
    name: backpack_radio
    param:
    - name: use_sim_time
      value: true
    - name: swarm.size
      value: 20
    - name: arena_frame.bounds
      value:
      - 0.0
      - 3.5
      - 0.0
      - 3.5
    - name: arena_frame.origin
      value:
      - 0.0
      - 0.0
      - 0.0
    - name: arena_frame.yaw
      value: 0.0
    - name: arena_frame.up
      value: z
    - name: transport
      value: udp
    - name: udp.remote_port
      value: 47800
    - name: udp.local_port
      value: 47801
- node:
    pkg: arena_sim
    exec: arena_sim
    name: arena_sim
    param:
    - name: swarm.size
      value: 20
    - name: arena_frame.bounds
      value:
      - 0.0
      - 3.5
      - 0.0
      - 3.5
    - name: arena_frame.origin
      value:
      - 0.0
      - 0.0
      - 0.0
    - name: arena_frame.yaw
      value: 0.0
    - name: arena_frame.up
      value: z
    - name: arena
      value: $(find-pkg-share cyborg_common)/config/arenas/paper.yaml
    - name: seed
      value: 1
    - name: real_time_factor
      value: 1.0
    - name: base_station.port
      value: 47800
    - name: base_station.driver_port
      value: 47801
    - name: start.mocap_subscribers
      value: 2
    - name: sensors.enabled
      value: false
