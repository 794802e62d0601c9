# Localizer configuration of test/ros/time_offsets_save.test (loaded over config/default.yaml): one input with
# a fixed time offset, one with an online estimate; no messages arrive, so the estimate stays at its prior.
model: 2d
initialization: {mode: pose, pose: [0.0, 0.0, 0.0, 0.0]}
map: {source: none}
gps_origin: {projection: local_cartesian, latitude: 49.0, longitude: 8.4, altitude: 0.0}
inputs:
  - {name: wheel_odometry, type: odometry, topic: wheel/odom, time_offset: 0.03}
  - {name: gps, type: gps, topic: gps/fix, use_altitude: false, time_offset: -0.1, estimate_time_offset: true,
     time_offset_stddev: 0.05}
