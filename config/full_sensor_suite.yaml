# Every input type with the scenario simulator's topics (nodes/simulator, config/simulator.yaml): GPS, wheel
# odometry, IMU, steering (car profile), road height, lidar landmarks, camera landmarks and lane lines.
# Loaded over config/default.yaml; every key is documented there.
model: 3d
vehicle_profile: car
motion:
  wheelbase: 2.8            # [m] the simulated vehicle's
initialization:
  mode: gps
map:
  source: topic             # the map server's latched `map`
inputs:
  - name: gps
    type: gps
    topic: gps/fix
    # time_offset: -0.1          # [s] fix latency, when known (docs/NODE.md) [default 0.0]
    # estimate_time_offset: true # estimate it online (turns and speed changes make it observable) [default false]
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
    use_lateral_velocity: true
    # A car's wheel speed is off by its tyre radius (0.5-1 %): estimated online, as the evaluation on the
    # realistic scenario does (docs/EVALUATION.md "Real roads"); a state near 0 costs nothing without an error.
    estimate_scale: true
    scale_stddev: 0.02         # prior stddev of the scale factor
  - name: imu
    type: imu
    topic: imu/data
    estimate_gyro_bias: true   # the yaw-rate bias of a MEMS gyro (about 0.003 rad/s), estimated online
    gyro_bias_stddev: 0.01     # [rad/s] prior stddev
    # Not the specific force: its x component is g sin(alpha) + dv/dt, and no state holds dv/dt. The demo
    # drive accelerates at 1 m/s^2 for 4-5 s (= 5.8 deg of climb angle) and brakes at 2 m/s^2; fused as white
    # noise at 100 Hz that pulls the climb angle off by degrees with a 0.3 deg sigma (position NEES in the
    # hundreds). The climb angle comes from the lane lines, landmarks, road height and GPS instead.
    use_longitudinal_accel: false
  - name: steering
    type: steering
    topic: vehicle/steering_angle
  - name: road_height
    type: road_height
    topic: road_height
  - name: lidar_landmarks
    type: points3d
    topic: lidar/landmarks
    max_range: 60.0
  - name: camera_landmarks
    type: camera_points
    topic: camera/landmarks
    camera_info_topic: camera/camera_info
    max_range: 90.0
    # time_offset: -0.05         # [s] exposure -> stamp of the detection pipeline [default 0.0]
  - name: camera_lane_lines
    type: camera_lines
    topic: camera/lane_lines
    camera_info_topic: camera/camera_info
    max_range: 50.0
    polyline_types: [line_thin, line_thick, stop_line]
    # Wait for 1.1 deg of heading stddev: the GPS start in a curve has ~8 deg, and lines matched from there
    # to the wrong segments of curved markings converged to a wrong pose with a tight covariance.
    max_yaw_stddev: 0.02
