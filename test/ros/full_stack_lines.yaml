# test/ros/full_stack.test: GPS, wheel odometry, IMU, steering and the camera lane lines of
# config/full_sensor_suite.yaml (no landmarks, no road height), on the same simulated messages as the full
# localizer; no TF (the full localizer publishes map -> odom).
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
- name: camera_lane_lines
  type: camera_lines
  topic: camera/lane_lines
  camera_info_topic: camera/camera_info
  max_range: 50.0
  polyline_types: [line_thin, line_thick, stop_line]
  max_yaw_stddev: 0.02
publish_tf: false
