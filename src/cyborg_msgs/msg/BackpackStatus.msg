# The radio driver's view of one backpack, on /radio/status.

uint8 LINK_UNKNOWN = 0   # nothing heard yet
uint8 LINK_UP = 1        # acks or telemetry arriving
uint8 LINK_DOWN = 2      # transport down, or no ack within the timeout

std_msgs/Header header
uint16 cyborg_id
uint8 link_state
float32 battery          # V, from the last telemetry; 0 (unknown) when none was received
float32 link_quality     # 0..1, from the last telemetry
uint32 frames_sent
uint32 frames_acked
uint32 frames_dropped
uint32 commands_clamped  # amplitude lowered to the configured maximum
uint32 commands_refused  # e-stop, duty-cycle limit, unknown backpack, link down, bad or 0 on the wire
uint32 commands_unacknowledged  # sent, but the base station refused or never acked the frame
float64 stimulated_time  # s, total duration of the pulses admitted and sent
bool estop               # the e-stop is set
