# Clearpath Jackal (skid-steer, no GPS): wheel odometry + IMU, e.g. robot_localization's test2.bag.
# Loaded over config/default.yaml; every key is documented there.
# Without GPS the estimate is relative to the start: the filter starts at initialization.pose (the origin of
# map_frame) with the first measurement, its yaw taken from the IMU's orientation (an AHRS with a
# magnetometer gives an absolute heading, as robot_localization uses it), its climb angle likewise.
model: 3d
vehicle_profile: skid       # turns on the spot: no bicycle constraint
frequency: 30.0
odom_frame: odom
initialization:
  mode: pose
  pose: [0.0, 0.0, 0.0, 0.0]
  heading_from_imu: imu
  position_stddev: 0.01     # [m] the start defines the origin
  velocity_stddev: 0.1      # [m/s] the robot stands at the start
  vertical_velocity_stddev: 0.1   # [m/s]
map:
  source: none
motion:
  accel_psd: 0.5            # [m^2/s^3] a small robot: gentle accelerations
  yaw_accel_psd: 1.0        # [rad^2/s^3] skid steering turns quickly
inputs:
  - name: wheel_odometry
    type: odometry
    topic: /jackal_velocity_controller/odom
    use_speed: true
    # Skid steering's wheel yaw rate is far off while turning (over test2.bag it integrates to 35.7 rad, the
    # gyro to 4.8 rad, the IMU orientation changes by 4.77 rad): the IMU alone drives the yaw rate.
    use_yaw_rate: false
    use_lateral_velocity: true
  - name: imu
    type: imu
    topic: /imu/data
    use_yaw_rate: true
    # The robot vibrates: in test2.bag the y gyro scatters with 0.06 rad/s and the x accelerometer with
    # 1.3 m/s^2 while the messages claim 0.005 rad/s and 0.005 m/s^2. The pitch rate is left out; the climb
    # angle comes from the gravity component of the specific force, with the vibration as unmodelled noise.
    use_pitch_rate: false
    # Kept although no state holds dv/dt: the robot's accelerations (~0.5 m/s^2) lie inside
    # unmodelled_accel_variance, and nothing else observes the climb. Replayed on test2.bag (docs/NODE.md, "The
    # Jackal bag"): with it the final z is 0.29 m (stddev 0.45; robot_localization 0.74 m), without it -2.58 m
    # (stddev 11.9; horizontally 0.30 instead of 0.46 m from robot_localization).
    use_longitudinal_accel: true
    unmodelled_accel_variance: 2.0
