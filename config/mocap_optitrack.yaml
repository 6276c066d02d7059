# OptiTrack Motive through mocap_driver (libmotioncapture's NatNet client, from PyPI). In Motive,
# stream rigid bodies to this machine (unicast or multicast) and name them cyborg00 ... cyborg19.
# One file for the driver and the run (the bridge reads the driver's /mocap/frame by default):
#   scripts/ros2_run.sh mocap_driver mocap_driver --ros-args --params-file config/mocap_optitrack.yaml &
#   scripts/real_run.sh --mocap-params config/mocap_optitrack.yaml
# The driver asks Motive for its server info first and fails within 2 s if nothing answers.
/**:
  ros__parameters:
    arena_frame:
      up: "y"                    # Motive streams Y up by default (quoted: unquoted y is true to rcl); every node reads it
      # origin and yaw: where the field's corner lies in Motive's coordinates (config/swarm.yaml)
mocap_driver:
  ros__parameters:
    system: optitrack
    hostname: "192.168.1.10"     # the Motive PC: an IP address (libmotioncapture takes no names)
    options: "port_command=1510" # Motive's command port; add interface_ip=A.B.C.D for multicast on one NIC
