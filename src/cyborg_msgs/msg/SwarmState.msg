# Every cyborg of the swarm at one instant, as parallel arrays: index k of each array describes
# the same cyborg. Primitive arrays rather than a sequence of nested messages because rclpy
# converts those element by element (measured in the README, "Message layout").
# Published by mocap_bridge on /swarm/state and by arena_sim (ground truth) on /arena/truth.

uint8 ROLE_LEADER = 0
uint8 ROLE_FOLLOWER = 1

# condition[] values (ground truth only)
uint8 CONDITION_WALKING = 0
uint8 CONDITION_RESTING = 1
uint8 CONDITION_RESPONDING = 2   # carrying out a response to a stimulus
uint8 CONDITION_ENTANGLED = 3
uint8 CONDITION_WEDGED = 4
uint8 CONDITION_OVERTURNED = 5

# stamp: mocap_bridge's clock when it received the newest pose used (never a pose's own stamp, so
# a fault of the mocap clock stays in the bridge); frame_id: the arena frame.
# No field is ever NaN: a cyborg never seen has tracked false, x = y = 0 and
# last_valid_pose_time 0 (unknown).
std_msgs/Header header

uint16[] id                    # cyborg id; by convention 0 is the leader
uint8[] role                   # ROLE_LEADER or ROLE_FOLLOWER
bool[] tracked                 # false once no valid pose arrived for longer than the tracking timeout
float64[] last_valid_pose_time # s, in the header's clock: when the last valid pose was received (0: never)
float64[] x                    # m, arena frame (last known value while untracked)
float64[] y                    # m, arena frame
float64[] heading              # rad, body yaw, counter-clockwise from +x, in (-pi, pi]
float64[] vx                   # m/s, arena frame
float64[] vy                   # m/s, arena frame
float64[] speed                # m/s, norm of (vx, vy)
float64[] moving_direction     # rad, direction of motion (atan2(vy, vx)); heading when too slow to tell

# Ground truth only (arena_sim on /arena/truth); empty in the mocap bridge's /swarm/state.
float32[] responsiveness       # 0..1: habituation lowers it, rest restores it
uint8[] condition              # CONDITION_*
