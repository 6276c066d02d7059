# One stimulation pulse train for one cyborg, as the radio reports it: on /radio/applied (sent,
# after its safety layer, and acknowledged by the base station) and on /radio/unacknowledged (sent,
# but refused or never acknowledged). What the tracker asks for travels as a StimulusRound on
# /swarm/stimulus, with the same fields. No field is NaN.

uint8 KIND_LEFT = 0        # the insect turns left: the right antenna (turns are contraversive)
uint8 KIND_RIGHT = 1       # the insect turns right: the left antenna
uint8 KIND_ACCELERATE = 2  # cerci: the insect runs forward

std_msgs/Header header    # /radio/applied: when its ack was read; /radio/unacknowledged: when it was given up
uint16 cyborg_id
uint8 kind
float32 amplitude          # V, never above 2.5
float32 duration           # s
float32 pulse_frequency    # Hz
float32 heading_error      # rad, theta_i that caused the decision (signed, left positive)
float32 speed              # m/s, v_i that caused the decision
