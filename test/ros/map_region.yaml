# Localizer configuration of test/ros/map_region.test (loaded over config/default.yaml): the map comes from the
# get_map_region service around the estimate.
model: 3d
initialization: {mode: pose, pose: [0.0, 0.0, 0.0, 0.0]}
map:
  source: service
  region_radius: 100.0
  refresh_distance: 30.0
  request_period: 0.2
inputs:
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
  - name: lane_lines
    type: camera_lines
    topic: camera/lane_lines
    camera_info_topic: camera/camera_info
