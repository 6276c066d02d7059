# The swarm and its arena frame: read by every node (the `/**` section applies to all of them).
# The paper's set-up: 20 cyborgs, cyborg 0 the leader, 19 followers.
/**:
  ros__parameters:
    swarm:
      size: 20                         # cyborgs, ids 0 .. size-1
      leader_id: 0                     # the cyborg that knows the goal
      body_name_format: "cyborg{id:02d}"  # mocap rigid-body names: cyborg00 ... cyborg19
      # m, x y of each fixed UWB anchor in the arena frame (onboard sensing; [] for none):
      # one at each corner of the paper's 3.5 m field
      uwb_anchors: [0.0, 0.0, 3.5, 0.0, 3.5, 3.5, 0.0, 3.5]
    # The arena frame (cyborg_common/arena_frame.py): the field in arena coordinates, and where
    # the arena lies in the mocap system's coordinates (mocap_bridge maps poses into it once)
    arena_frame:
      name: arena                      # frame_id of everything in arena coordinates (/swarm/state, plans, goals)
      bounds: [0.0, 3.5, 0.0, 3.5]     # m, x_min x_max y_min y_max: the paper's 3.5 m x 3.5 m field
      origin: [0.0, 0.0, 0.0]          # m, the field's corner (arena origin) in the mocap's coordinates
      yaw: 0.0                         # rad, from the mocap's x axis to the arena's, counter-clockwise from above
      up: z                            # the mocap's up axis: z (Vicon, Qualisys, VRPN) or "y" (OptiTrack Motive; quoted, or rcl reads it as true)
