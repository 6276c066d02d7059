# mocap_driver: a mocap system's frames (libmotioncapture, the motioncapture wheel) as
# cyborg_msgs/MocapFrame on mocap/frame, which mocap_bridge reads by default (input: frame).
#   scripts/ros2_run.sh mocap_driver mocap_driver --ros-args -p system:=vicon -p hostname:=<PC>
# Systems: mock, vicon, optitrack, optitrack_closed_source, qualisys, vrpn, nokov, fzmotion,
# motionanalysis. Poses are published in the system's coordinates: arena_frame.* in
# config/swarm.yaml says where the field lies in them (OptiTrack streams Y up by default).
mocap_driver:
  ros__parameters:
    system: mock
    hostname: ""                 # the mocap PC (VICON, Qualisys, NOKOV) or NatNet server (OptiTrack: an IP address)
    options: ""                  # more connection options, key=value;... (config/mocap_optitrack.yaml)
    # the mock's rigid bodies, name(x,y,z,qw,qx,qy,qz) in m: here three cyborgs on the field
    rigid_bodies: "cyborg00(0.5,1.0,0.02,1,0,0,0);cyborg01(0.8,1.0,0.02,1,0,0,0);cyborg02(1.1,1.0,0.02,1,0,0,0)"
    frame_topic: mocap/frame
    frame_id: world
    frame_timeout: 5.0           # s for the first frame with a rigid body (else exit 1, naming the system), and without one before the feed is reported stopped
