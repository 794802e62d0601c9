# The camera path from pixels (launch/from_images.launch, docs/DETECTOR.md): GPS, wheel odometry, IMU and the
# lane lines that the lane-marking detector finds in the rendered camera images (map_id 0: associated here).
# Loaded over config/default.yaml; every key is documented there.
model: 3d
vehicle_profile: auto
initialization:
  mode: gps
map:
  source: topic
out_of_order_window: 1.0    # [s] images reach the detector a few hundred ms after their exposure
inputs:
  - name: gps
    type: gps
    topic: gps/fix
    position_variance: 1.0
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
    use_speed: true
    use_yaw_rate: true
    use_lateral_velocity: true
  - name: imu
    type: imu
    topic: imu/data
    use_yaw_rate: true
    use_pitch_rate: true
    # Not the specific force (as config/full_sensor_suite.yaml): its x component is g sin(alpha) + dv/dt and no
    # state holds dv/dt, so braking for a bend reads as a climb angle of degrees with a tenth-degree sigma. The
    # camera then sits a metre too high, every lane line misses its prediction and the few that pass the gate
    # pull the estimate sideways along the one direction a single line cannot see (lateral offset / height).
    use_longitudinal_accel: false
  - name: detected_lane_lines
    type: camera_lines
    topic: camera/detected_lines
    camera_info_topic: camera/render/camera_info
    rectified: true           # the detector publishes rectified lines (it rectifies raw images itself)
    max_range: 40.0
    polyline_types: [line_thin, line_thick, stop_line]
    max_yaw_stddev: 0.02
