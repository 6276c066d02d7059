# The paper's measures as a run goes, on /swarm/live_metrics (swarm_bag's live_view): for
# watching a run live (Foxglove plots them); the report computes them again from the bag.

std_msgs/Header header
uint16[] id                  # cyborg ids
float64[] autonomy           # 0..1 per cyborg: share of the run so far without stimulation (acknowledged stimuli)
float64 autonomy_leader      # 0..1
float64 autonomy_followers   # 0..1, the followers' mean
float64 min_pair_distance    # m, smallest distance between two tracked cyborgs; -1 when fewer than two are tracked
uint32 pulses                # acknowledged pulse trains so far
