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
    - from: $(find-pkg-share swarm_experiment)/launch/sim.shared.yaml
    - name: use_sim_time
      value: true
- node:
    pkg: mocap_bridge
    exec: mocap_bridge
    name: mocap_bridge
    param:
    - from: $(find-pkg-share swarm_experiment)/launch/sim.shared.yaml
    - name: use_sim_time
      value: true
- node:
    pkg: tgi_planner
    exec: swarm_planners
    name: swarm_planners
    param:
    - from: $(find-pkg-share swarm_experiment)/launch/sim.shared.yaml
    - name: use_sim_time
      value: true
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
    - from: $(find-pkg-share swarm_experiment)/launch/sim.shared.yaml
    - name: use_sim_time
      value: true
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
    - from: $(find-pkg-share swarm_experiment)/launch/sim.shared.yaml
    - name: use_sim_time
      value: true
- node:
    pkg: backpack_radio
    exec: backpack_radio
    name: backpack_radio
    param:
    - from: $(find-pkg-share swarm_experiment)/launch/sim.shared.yaml
    - name: use_sim_time
      value: true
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
    - from: $(find-pkg-share swarm_experiment)/launch/sim.shared.yaml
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
