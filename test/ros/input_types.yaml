# Localizer configuration of test/ros/input_types.test (loaded over config/default.yaml): the drop-in input
# types on synthetic messages.
model: 3d
odom_frame: ""
initialization:
  mode: pose
  pose: [0.0, 0.0, 0.0, 0.0]
  position_stddev: 20.0     # the absolute pose is 6 m away
  yaw_stddev: 1.0           # the IMU's yaw is 0.8 rad from the configured one
inputs:
  - name: pose_absolute
    type: pose
    topic: pose/absolute
  - name: pose_differential
    type: pose
    topic: pose/relative
    differential: true
  - name: twist
    type: twist
    topic: twist
  - name: imu
    type: imu
    topic: imu/data
    use_pitch_rate: false
    use_orientation_yaw: true
