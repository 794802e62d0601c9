# Localizer configuration of test/ros/input_types_gnss.test (loaded over config/default.yaml): a dual-antenna
# heading and a receiver's velocity on synthetic messages.
model: 2d
odom_frame: ""
gps_origin: {projection: utm, latitude: 49.0, longitude: 8.4, altitude: 0.0}
initialization:
  mode: pose
  pose: [0.0, 0.0, 0.0, 0.0]
  yaw_stddev: 1.0           # the heading input says 0.8 rad
inputs:
  - name: heading
    type: gnss_heading
    topic: gnss/heading
  - name: gps
    type: gps
    topic: gps/fix          # no fixes in this test: only the velocity
    use_altitude: false
    velocity_topic: gps/velocity
