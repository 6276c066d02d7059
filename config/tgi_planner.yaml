# Motion planning: TGI followers, the leader's goal planner, and the BOIDS and individual-control
# baselines. `/**` applies to every planner node; the sections below to one executable each.
/**:
  ros__parameters:
    control_rate: 10.0          # Hz, at most: a plan on each new swarm state at most every 0.1 s
    goal:                       # the position known to the leader (and to individual control) only
      position: [3.0, 1.75]     # m, arena frame; the paper arena's goal (config/arenas/paper.yaml)
      radius: 0.4               # m, the goal region (also gather's meeting place round the leader's announced point)
      arrival_tolerance: 0.0    # m; 0: the leader (and individual control) is steered to the goal
                                #   point throughout, as in the paper. > 0 (our addition): it holds,
                                #   unstimulated, once this close, while inside the goal region
      speed_gain: 1.0           # 1/s, V_des = speed_gain * (p_goal - q)
    tgi:                        # the authors' TGI.m: 18 sectors, r_free : r_s = 1 : 5, M = 5;
      sensing_range: 1.5        # m, r_s   (TGI.m's 5 units scaled by 0.3 m/unit, the spread of
      free_range: 0.3           # m, r_free  20 insects on a 3.5 m field)
      free_threshold: 5         # M: free motion when m_i > M
      sectors: 18               # s
      leader_weight: 0.0        # the leader counts as this many followers; 0 means N (19), as in the paper
      k_m: 1.0                  # 1/s, V_des = k_m f_m + k_r f_r
      k_r: 0.01                 # m^2/s; a neighbour at 0.1 m adds 0.1 m/s of repulsion (0 disables)
      cohesion: paper           # paper | relay | gather (our extensions, src/tgi_planner/README.md; the algorithms tgi_relay, tgi_gather)
    boids:                      # Reynolds' rules with the common steering weights
      sensing_range: 1.5        # m, as TGI's r_s, so both see the same neighbours
      separation_range: 0.15    # m, about two body lengths: separation acts on close pairs
      w_separation: 1.5
      w_alignment: 1.0
      w_cohesion: 1.0
      w_leader: 1.0
      speed: 0.05               # m/s, |V_des| per unit-weight steering vector
    conventional:               # the stall recovery of the leader, individual control and gather's called followers (Tran-Ngoc et al. 2023)
      stall_window: 10.0        # s
      stall_progress: 0.05      # m, less progress toward the goal over the window is a stall
      escape_angle: 1.5708      # rad, 90 degrees off the goal direction
      escape_duration: 6.0      # s, the first escape at an obstacle
      stall_radius: 0.3         # m: a stall this close to the last is the same obstacle: the escape doubles
      max_escalations: 3        # 6, 12, 24 s on one side, then the other side

follower_planner:
  ros__parameters:
    algorithm: tgi              # tgi | boids | individual

swarm_planners:
  ros__parameters:
    algorithm: tgi
    followers: all              # 'all' or ids such as '1-5,9'
