# The swarm: read by every node (the `/**` section applies to all of them).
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
