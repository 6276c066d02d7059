# One planning round on /swarm/plans: what a planner wants each of its cyborgs to do next (the
# paper's motion planning output), decided on one swarm state and sent at once, as parallel
# arrays: index k of each array is one cyborg's plan. Arrays rather than a sequence of nested
# plans because rclpy converts those element by element (docs/history.md, "A round of nested
# plans"); the tracker decides a round as it arrives. swarm_planners sends its followers' round,
# leader_planner and a follower_planner a round of one.
# In HOLD and FREE_MOTION there is no desired motion: the tracker applies no stimulus.

uint8 MODE_HOLD = 0               # nothing to follow: no stimulus rather than wandering under stimulation
uint8 MODE_FREE_MOTION = 1        # FM rule: enough neighbours in the free range, the insect moves on its own
uint8 MODE_MOVE_TOWARD_CROWD = 2  # MTC rule: steer toward the target cyborg in the target sector
uint8 MODE_GO_TO_GOAL = 3         # leader, individual control, a follower tgi_gather calls: steer toward a goal point
uint8 MODE_FLOCK = 4              # BOIDS baseline: separation, alignment, cohesion, leader following

# stamp: the stamp of the swarm state the round was planned on; frame_id: its frame.
std_msgs/Header header
string algorithm                    # the planner's: tgi | tgi_relay | tgi_gather | boids | individual | leader

uint16[] cyborg_id
uint8[] mode                        # MODE_*
float32[] weighted_neighbour_count  # m_i: neighbours in the free range, the leader weighted more
int16[] target_sector               # index of the target sector, -1 when none
int32[] target_cyborg_id            # id of the target cyborg, -1 when none (e.g. a last known position)
float64[] target_x                  # m, p_target (or p_goal): what the cyborg is steered toward; 0 when none
float64[] target_y                  # m
float64[] desired_orientation       # rad, angle of o_des = phi(f_m) (eq. 5; V_des's if f_m is 0); 0 without desired motion
float64[] desired_x                 # m, q_des = q_i + V_des dt; 0 without desired motion
float64[] desired_y                 # m
float64[] desired_vx                # m/s, V_des = k_m f_m + k_r f_r; 0 without desired motion
float64[] desired_vy                # m/s
