# test/ros/full_stack.test: full_stack_lines.yaml without the lane lines: GPS, wheel odometry, IMU and
# steering of config/full_sensor_suite.yaml; no TF.
model: 3d
vehicle_profile: car
motion: {wheelbase: 2.8}
initialization: {mode: gps}
map: {source: topic}
inputs:
- {name: gps, type: gps, topic: gps/fix}
- {name: wheel_odometry, type: odometry, topic: wheel/odom, use_lateral_velocity: true}
- {name: imu, type: imu, topic: imu/data, use_longitudinal_accel: false}
- {name: steering, type: steering, topic: vehicle/steering_angle}
publish_tf: false
