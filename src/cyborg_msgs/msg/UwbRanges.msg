# One round of UWB two-way ranging: every exchange that completed between two cyborgs' backpacks,
# or between a backpack and a fixed anchor, as parallel arrays (index k of each array is one
# exchange). A dropped exchange is absent, never zeroed.
# Published by arena_sim (sensors.enabled) on uwb/ranges; read by onboard_localiser.

# stamp: when the round was measured; frame_id: the arena frame (the anchors' positions are in it).
std_msgs/Header header

uint16[] from_id               # the cyborg that ranged
uint16[] to_id                 # the other cyborg's id, or the anchor's index when to_anchor is true
bool[] to_anchor               # true: to_id indexes swarm.uwb_anchors
float32[] distance             # m, as measured (a non-line-of-sight path reads long)
float32[] variance             # m^2, the radio's stated variance of the distance
