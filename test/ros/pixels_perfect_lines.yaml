# pixels_end_to_end.test: the comparison localizer with the simulator's ideal lane lines (known map ids, no
# misses) instead of the detected ones; otherwise config/from_images.yaml.
publish_tf: false
inputs:
  - {name: gps, type: gps, topic: gps/fix, position_variance: 1.0}
  - {name: wheel_odometry, type: odometry, topic: wheel/odom, use_speed: true, use_yaw_rate: true,
     use_lateral_velocity: true}
  - {name: imu, type: imu, topic: imu/data, use_yaw_rate: true, use_pitch_rate: true,
     use_longitudinal_accel: false}
  - {name: ideal_lane_lines, type: camera_lines, topic: camera/lane_lines, camera_info_topic: camera/camera_info,
     max_range: 40.0, polyline_types: [line_thin, line_thick, stop_line], max_yaw_stddev: 0.02}
