# A stimulus the radio refused before sending it, on /radio/refused: what the tracker asked for
# and why it never went out (the e-stop, the safety layer's limits, a link that is down). Counted
# per backpack in BackpackStatus.commands_refused and on /diagnostics. No field is NaN.

std_msgs/Header header    # when it was refused
Stimulus stimulus         # the request, as the tracker sent it (its own header left unset)
string reason             # estop, link_down, unknown_backpack, duty_cycle, bad_command or below_resolution
