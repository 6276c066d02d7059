"""Radio driver for the stimulation backpacks (wire protocol: cyborg_common.radio_protocol).

- :mod:`backpack_radio.safety`: amplitude clamp, duty-cycle limit, refusals.
- :mod:`backpack_radio.driver`: batching, acks, link state, watchdogs, e-stop, reconnects.
- :mod:`backpack_radio.transports`: serial, UDP, dry run.
- :mod:`backpack_radio.node`: the rclpy node.
"""
