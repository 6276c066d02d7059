# Each cyborg's walking speed as its backpack infers it from the step frequency (body vibration
# in the IMU), one sample per IMU period, as parallel arrays.
# Published by arena_sim (sensors.enabled) on imu/step_speeds; read by onboard_localiser.

# stamp: when the speeds were measured.
std_msgs/Header header

uint16[] id                    # cyborg id
float32[] speed                # m/s, along the body axis, never negative
float32[] variance             # m^2/s^2, of the speed
