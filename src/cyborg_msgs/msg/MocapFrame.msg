# One motion-capture frame: every rigid body the system saw at one instant, in one message, as a
# multi-body mocap driver reports it (one message per frame instead of one PoseStamped per body:
# at 100 cyborgs and 100 Hz, 100 messages per second through each Python node instead of 10,000).
# Flat primitive arrays, not a sequence of nested Pose messages, because rclpy converts those
# element by element (README, "Message layout").
# Published by arena_sim on /mocap/frame with mocap.layout "frame"; read by mocap_bridge with
# input "frame".

# stamp: the frame's capture time; frame_id: the mocap world frame.
std_msgs/Header header

uint64 frame_number            # frames since the source started; a gap is a lost frame
string[] body_names            # the bodies the frame shows; an occluded body is absent, never zeroed
float64[] position             # m, x y z per body: position[3i:3i+3] belongs to body_names[i]
float64[] orientation          # quaternion x y z w per body: orientation[4i:4i+4]
