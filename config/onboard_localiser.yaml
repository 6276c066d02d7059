# onboard_localiser: each cyborg's pose from its own IMU and UWB ranges (sim_run.sh --sensing
# onboard). The sensors state their own noise in their messages; these are the filter's
# assumptions. The anchors' positions are swarm.uwb_anchors (config/swarm.yaml).
onboard_localiser:
  ros__parameters:
    publish_rate: 20.0           # Hz of onboard/state (the rate mocap_bridge publishes at)
    localiser:
      gyro_bias_prior: 0.0087    # rad/s: the BMI270's zero-rate offset (0.5 deg/s, 1 sigma)
      gyro_bias_walk: 0.0001     # rad/s^2/sqrt(Hz): ASSUMPTION, as arena_sim's imu.gyro_bias_walk
      position_process_noise: 0.02   # m/sqrt(s): ASSUMPTION (slips on sand, pushes by neighbours)
      gate: 3.0                  # std devs: a longer innovation is an outlier (through a rock)
      max_position_sigma: 0.25   # m: tracked while the position's std is at most this
      lost_position_sigma: 1.0   # m: beyond it the estimate is dropped until fixed again
