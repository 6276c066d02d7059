# One planning round on /swarm/plans: every plan a planner made on one swarm state, sent at once
# (swarm_planners: all its followers; the leader planner or a follower_planner: a round of one), so
# the tracker decides the round in one go and a recorder takes one message, not one per cyborg.

# stamp: the stamp of the swarm state the round was planned on (each plan carries it too).
std_msgs/Header header
MotionPlan[] plans
