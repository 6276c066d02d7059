# A real VICON/OptiTrack system through vrpn_mocap (ros2 run vrpn_mocap client_node ...):
#   ros2 run mocap_bridge mocap_bridge --ros-args --params-file config/mocap_vrpn.yaml
# Name the rigid bodies cyborg00 ... cyborg19 in the mocap software (or change
# swarm.body_name_format in config/swarm.yaml).
mocap_bridge:
  ros__parameters:
    input: poses                 # vrpn_mocap publishes one PoseStamped per rigid body
    topic_pattern: "/vrpn_mocap/{body}/pose"
    frame_id: world
