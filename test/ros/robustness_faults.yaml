# Localizer configuration of test/ros/robustness_faults.test (loaded over config/default.yaml): GPS, wheel
# odometry, IMU, steering and camera lane lines on the demo town, so that pausing the camera and GPS leaves
# dead reckoning (the covariance must grow) and a GPS offset has no map-based filter contradicting it.
model: 3d
vehicle_profile: car
motion:
  wheelbase: 2.8
initialization:
  mode: gps
map:
  source: topic
inputs:
  - name: gps
    type: gps
    topic: gps/fix
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
    use_lateral_velocity: true
  - name: imu
    type: imu
    topic: imu/data
    # Not the specific force: a car's dv/dt would read as climb (no state holds it). Replayed on a 60 s demo
    # drive (simulate_bag seed 1) it changed nothing (horizontal RMSE 0.011 m, vertical 0.004 m either way)
    # but gated 2 IMU messages: the lines, landmarks and GPS altitude hold the height here.
    use_longitudinal_accel: false
  - name: steering
    type: steering
    topic: vehicle/steering_angle
  - name: lidar_landmarks
    type: points3d
    topic: lidar/landmarks
    max_range: 60.0
  - name: camera_lane_lines
    type: camera_lines
    topic: camera/lane_lines
    camera_info_topic: camera/camera_info
    max_range: 50.0
    polyline_types: [line_thin, line_thick, stop_line]
    max_iterations: 2
