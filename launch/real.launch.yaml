# Written by `python -m swarm_experiment.launch_files` from graph.py: do not edit.
launch:
- arg:
    name: mocap_params
    default: $(find-pkg-share cyborg_common)/config/mocap_vrpn.yaml
- arg:
    name: radio_params
    default: $(find-pkg-share cyborg_common)/config/radio_serial.yaml
- arg:
    name: algorithm
    default: tgi
- arg:
    name: out
    default: real_run
- node:
    pkg: backpack_radio
    exec: backpack_radio
    name: backpack_radio
    param:
    - from: $(var mocap_params)
    - from: $(var radio_params)
- node:
    pkg: swarm_bag
    exec: record
    name: recorder
    args: -a -o $(var out)/bag --max-bag-duration 0
- node:
    pkg: mocap_bridge
    exec: mocap_bridge
    name: mocap_bridge
    param:
    - from: $(var mocap_params)
- node:
    pkg: stim_tracker
    exec: stim_tracker
    name: stim_tracker
    param:
    - from: $(var mocap_params)
- node:
    pkg: tgi_planner
    exec: leader_planner
    name: leader_planner
    param:
    - from: $(var mocap_params)
- node:
    pkg: tgi_planner
    exec: swarm_planners
    name: swarm_planners
    param:
    - from: $(var mocap_params)
    - name: algorithm
      value: $(var algorithm)
