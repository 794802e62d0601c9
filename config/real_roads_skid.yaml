# Localizer configuration of the realistic evaluation (scripts/evaluate_real_roads, docs/EVALUATION.md), skid
# profile; loaded over config/default.yaml. The evaluation sets initialization.pose to the drive's true start
# and runs two sensor sets: (a) gps, wheel_odometry, imu and (b) all inputs below (set (a) drops
# camera_lane_lines and lidar_landmarks by name). Online calibration keys are in
# config/real_roads_calibration.yaml (merged with --calibration).
model: 3d
vehicle_profile: skid
motion:
  wheelbase: 2.8            # [m] the simulated car's
initialization:
  mode: pose
map:
  source: topic
inputs:
  - name: gps
    type: gps
    topic: gps/fix
    estimate_time_offset: true   # the fixes describe the car 0.12 s after their stamp: estimated online
    time_offset_stddev: 0.1      # [s]
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
    use_speed: true
    use_yaw_rate: true
    use_lateral_velocity: true
    # The wheels are on the road: the map's road height under the estimate holds the height, which one lane
    # line cannot tell from the lateral offset (it observes their ratio) and GPS altitude (~1 m) does not hold.
    road_height_from_map: true
  - name: imu
    type: imu
    topic: imu/data
    use_yaw_rate: true
    use_pitch_rate: true
    # Not the specific force: its x component is g sin(alpha) + dv/dt and no state holds dv/dt. Fused as
    # white noise at 100 Hz, each acceleration from 0 to v reads as a climb of v^2 / 2g (3.3 m at 8 m/s):
    # the height drifted 2-3 m, which put every lane line off its marking.
    use_longitudinal_accel: false
  - name: camera_lane_lines      # map_id 0: associated by the localizer
    type: camera_lines
    topic: camera/lane_lines
    camera_info_topic: camera/camera_info
    max_range: 50.0
    max_iterations: 3         # the type's default: 2 left a far transverse line's update unconverged (real02)
    polyline_types: [line_thin, line_thick, stop_line]
    # Lines wait while the heading stddev exceeds 0.02 rad (the start's is 0.1): matched then, the first
    # lines pulled a standing car 2-4 m along the road with a tight covariance (real03 and real05 seed 1).
    max_yaw_stddev: 0.02
    # The map's marking heights are a survey's, with a smooth error common to every line of a frame: added to
    # each line's R, times the frame's line count (docs/MODEL.md). Without it the lines held the position to
    # 1-2 cm with 2-4 cm errors (real04 seed 1: NEES 3.4, 81 % inside the 95 % ellipse). 0.01 m: the map's
    # 0.05 m error (50 m correlation) relative to the road under the car, 10 m ahead.
    map_vertical_stddev: 0.01    # [m]
    map_horizontal_stddev: 0.0   # [m] this map's positions are exact; set a real map's accuracy
  - name: lidar_landmarks        # map_id 0: associated by the localizer
    type: points3d
    topic: lidar/landmarks
    max_range: 45.0
