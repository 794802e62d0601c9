# Localizer configuration of test/ros/robustness_load.test and scripts/load_test (over config/default.yaml):
# GPS, wheel odometry, a 1 kHz IMU and a camera with 200 landmark detections per frame at 30 Hz
# (src/dkff_localization/robustness/load.py). Queue sizes are the defaults.
model: 3d
# The fusion lag is read from every ~local_filters status (src/dkff_localization/robustness/load.py): at the
# output rate, as scripts/load_test needs it, not the 2 Hz default for monitors.
local_filters_frequency: 30.0
initialization:
  mode: gps
map:
  source: topic
gps_origin: {projection: local_cartesian, latitude: 49.0, longitude: 8.4, altitude: 100.0}
inputs:
  - name: gps
    type: gps
    topic: gps/fix
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
  - name: imu
    type: imu
    topic: imu/data
    use_pitch_rate: true
  - name: camera_landmarks
    type: camera_points
    topic: camera/landmarks
    camera_info_topic: camera/camera_info
    max_range: 100.0
