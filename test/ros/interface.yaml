# Localizer configuration of test/ros/interface.test (loaded over config/default.yaml).
model: 3d
initialization:
  mode: pose
  pose: [0.0, 0.0, 0.0, 0.0]
gps_origin: {projection: local_cartesian, latitude: 49.0, longitude: 8.4, altitude: 100.0}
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
  - name: lane_lines
    type: camera_lines
    topic: camera/lane_lines
    camera_info_topic: camera/camera_info
