# The pulse trains the tracker decided on one planning round, on /swarm/stimulus, as parallel
# arrays: index k of each array is one pulse train for one cyborg (the fields of Stimulus, whose
# KIND_* constants kind[] takes). The radio sends a round in one frame as it arrives. No field is
# NaN: the radio refuses a pulse with a non-finite field.

# stamp: the stamp of the swarm state the round was decided on.
std_msgs/Header header

uint16[] cyborg_id
uint8[] kind                # Stimulus.KIND_*
float32[] amplitude         # V, never above 2.5
float32[] duration          # s
float32[] pulse_frequency   # Hz
float32[] heading_error     # rad, theta_i that caused the decision (signed, left positive)
float32[] speed             # m/s, v_i that caused the decision
