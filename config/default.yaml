# dkff_localization: every parameter of the localizer node/nodelet with its meaning, unit and default.
# launch/localization.launch loads this file first and the chosen sensor-set config (e.g. gps_odom_imu.yaml)
# over it: maps merge key by key, the `inputs` list is replaced as a whole. A missing required key or a
# nonsensical value stops the node at startup with a message that names the key (docs/NODE.md).

model: 3d                   # 3d: Filter3D, 13 states with climb angle and vertical clothoid (paper eq 1-5);
                            # 2d: Filter2D, 7 states, flat road (eq 6-8). [default 3d]
vehicle_profile: auto       # car: bicycle constraint yaw_rate = v tan(phi) / L (eq 1); skid: yaw rate free (a
                            # skid-steer robot turns on the spot); auto: car when a steering input exists. [default auto]
frequency: 30.0             # [Hz] rate of odometry/filtered and TF, in [0.1, 1000]. [default 30.0]
local_filters_frequency: 2.0  # [Hz] rate of ~local_filters (its readers are monitors), in [0.01, 1000]; never
                            # above `frequency` (it goes out with an output tick). [default 2.0]
wait_for_inputs: auto       # always: fuse only as far as every input that is delivering has reached, so that
                            # the estimate does not depend on replay speed or machine load; never: fuse up to
                            # the clock and re-filter late data (lowest output latency live); auto: always with
                            # use_sim_time, else never. [default auto]
map_frame: map              # frame of the estimate and of the HD map. [default map]
odom_frame: odom            # TF map -> odom is published when base_link's parent is this frame, else
                            # map -> base_link; empty = always map -> base_link. [default odom]
base_frame: base_link       # the vehicle frame (on the ground under the rear axle). [default base_link]
publish_tf: true            # publish the map -> odom (or map -> base_link) transform. [default true]
out_of_order_window: 0.5    # [s] measurements up to this much older than the filter time are fused exactly
                            # (re-filtering from a saved state); older ones are dropped and counted. [default 0.5]
transform_timeout: 0.2      # [s] a message whose sensor transform is missing waits this long for it, then it
                            # is dropped with a warning; must be <= out_of_order_window. [default 0.2]
time_jump_threshold: 1.0    # [s] the ROS clock going back by more than this resets the filter (bag loop). [default 1.0]
diagnostics_window: 5.0     # [s] window of the per-input message rate in /diagnostics. [default 5.0]
unmodelled_variance: 0.01   # variance reported in odometry/filtered for components the model lacks (roll;
                            # z and pitch in 2d; their rates) [m^2, rad^2, (m/s)^2, (rad/s)^2]. [default 0.01]
time_offsets_file: ""       # where ~save_time_offsets and shutdown (and dkff_replay at the bag's end) write the
                            # current time offsets as `time_offset_seeds`; load that file over this configuration
                            # to seed the next run. "" = not written on shutdown. [default ""]
# time_offset_seeds: {gps: -0.12}   # [s] per input name: replaces that input's time_offset (written by the above)
master_watchdog: true       # standalone node: exit with code 2 when the ROS master is unreachable for
                            # master_watchdog_timeout or restarted (a new run_id), so that `respawn` starts it
                            # again on the new master (roscpp does not re-register). [default true]
master_watchdog_timeout: 3.0  # [s] in [0.001, 60]: how long the master may be unreachable. [default 3.0]
centralized: false          # true: every input in ONE local filter, which makes the DKFF exactly a centralized EKF
                            # (the first input's gate/fault options apply to all); for comparisons. [default false]

motion:                     # process model (docs/MODEL.md); spectral densities of white noise
  wheelbase: 2.7            # [m] L of the bicycle model (car profile). [default 2.7]
  accel_psd: 1.0            # [m^2/s^3] forward acceleration. [default 1.0]
  side_slip_psd: 0.01       # [m^2/s^3] body-lateral and body-vertical acceleration. [default 0.01]
  side_slip_time_constant: 0.5   # [s] the lateral/vertical body velocity relaxes to 0 with this. [default 0.5]
  yaw_accel_psd: 0.1        # [rad^2/s^3] skid: yaw acceleration (yaw-rate random walk). [default 0.1]
  yaw_slip_psd: 0.05        # [rad^2/s^3] car: deviation of the yaw rate from the bicycle rate (stationary
                            # stddev sqrt(psd tau / 2) = 0.16 rad/s: steering latency, gain error, understeer;
                            # docs/MODEL.md). [default 0.05]
  yaw_slip_time_constant: 1.0    # [s] car: that deviation relaxes to 0 with this. [default 1.0]
  steering_rate_psd: 0.1    # [rad^2/s] steering rate dphi/dt (urban turn-ins: 0.5 rad in about 1 s). [default 0.1]
  pitch_accel_psd: 0.0001   # [rad^2/s^3] 3d: deviation of the pitch rate from c0 v (eq 4). [default 0.0001]
  pitch_time_constant: 0.5  # [s] 3d: that deviation relaxes to 0 with this. [default 0.5]
  c1_psd: 1.0e-10           # [1/(m^4 s)] 3d: dc1/dt of the vertical clothoid (eq 3). [default 1e-10]
  max_step: 0.05            # [s] longer predictions are integrated in sub-steps of this. [default 0.05]
  max_climb_angle: 0.6      # [rad] |alpha| is clamped to this. [default 0.6]
  max_steering_angle: 1.2   # [rad] |phi| is clamped to this. [default 1.2]

initialization:
  mode: gps                 # gps: start at the first GPS fixes, heading from the direction of motion;
                            # pose: start at `pose` with the first measurement (GPS-free vehicles).
                            # initialpose / ~set_pose re-initialize in both modes. [default gps]
  pose: [0.0, 0.0, 0.0, 0.0]     # pose mode: [x [m], y [m], z [m], yaw [rad]] in map_frame. [default zeros]
  heading_from_imu: ""      # name of an imu input whose first orientation gives the initial yaw (and climb
                            # angle), e.g. an IMU with a magnetometer; "" = yaw from pose / the GPS track. [default ""]
  heading_distance: 15.0    # [m] gps mode: the antenna must move this far; the heading is a line fit through
                            # the fixes, carried to the track's end by the measured yaw rate. [default 15.0]
  max_heading_time: 30.0    # [s] gps mode: fixes older than this are forgotten (vehicle standing). [default 30.0]
  position_stddev: 1.0      # [m] initial position stddev where the source gives none. [default 1.0]
  yaw_stddev: 0.1           # [rad] initial yaw stddev (pose mode, set_pose without covariance); after a lost
                            # heading, a GPS track shorter than heading_distance whose heading is this accurate
                            # re-initializes. [default 0.1]
  velocity_stddev: 10.0     # [m/s] horizontal velocity: the speed at the start is unknown; a small value makes
                            # the filter reject the first odometry of a moving vehicle. [default 10.0]
  vertical_velocity_stddev: 0.5  # [m/s] 3d: vertical velocity. [default 0.5]
  yaw_rate_stddev: 0.2      # [rad/s] [default 0.2]
  alpha_stddev: 0.05        # [rad] climb angle. [default 0.05]
  alpha_rate_stddev: 0.02   # [rad/s] [default 0.02]
  phi_stddev: 0.1           # [rad] steering angle. [default 0.1]
  c0_stddev: 0.001          # [1/m] vertical curvature. [default 0.001]
  c1_stddev: 0.0001         # [1/m^2] its rate of change. [default 0.0001]
  road_from_map: true       # gps mode, 3d: the start height and climb angle from the map's ground-level
                            # polylines around the start (the vehicle stands on the road; GPS altitude is
                            # ~1 m noisy and lane lines linearized 1 m off converge to a wrong pose). [default true]
  road_radius: 8.0          # [m] horizontal search radius of those polylines. [default 8.0]
  road_polyline_types: [line_thin, line_thick, stop_line, curbstone, road_border, virtual]   # ground-level
                            # polyline types (not sign or light faces). [default as shown]

map:
  source: topic             # topic: the latched `map` (HdMap); service: regions from `get_map_region` around
                            # the estimate; none: no map (GPS/odometry/IMU only). The localizer works without
                            # a map and uses it as soon as it appears. [default topic]
  region_radius: 300.0      # [m] service: radius of each requested region. [default 300.0]
  refresh_distance: 100.0   # [m] service: request a new region after moving this far (< region_radius). [default 100.0]
  request_period: 1.0       # [s] service: how often the need for a new region is checked. [default 1.0]

robustness:                 # bounds on what is accepted (docs/ROBUSTNESS.md)
  max_array_size: 2000      # detections / image points / image lines per message; a larger array is dropped
                            # whole and counted (rejected_invalid, /diagnostics "too large"). [default 2000]
  association_sigmas: 3.0   # map-relative measurements wait (counted `waiting`) while this many stddevs of the
                            # estimate, projected into measurement space, reach half the distance between the
                            # candidates, or this many horizontal position stddevs reach half the input's
                            # max_range; 0 = never wait. [default 3.0]
  max_distance_from_map_origin: 1000000.0   # [m] set_pose / initialpose farther from the map origin are refused. [default 1e6]
  max_pose_position_stddev: 100.0       # [m] set_pose / initialpose with a larger position stddev (or a yaw
                            # stddev above pi rad) are refused. [default 100.0]
  reinitialize_after: 8.0   # [s] a GPS input gated or excluded this long, its fixes agreeing with each other and
                            # no map feature fused meanwhile, re-initializes the filter from its track (ERROR in
                            # /diagnostics, `reinitializations` in ~local_filters); 0 = never. [default 8.0]
  max_heading_stddev: 0.5   # [rad] beyond this yaw stddev after a silence of every input the heading is lost:
                            # every input but a pose or heading waits (counted `waiting`) until the filter is
                            # re-initialized from the GPS track driven since (initialization.yaw_stddev,
                            # heading_distance) or a direct heading measurement; 0 = never.
                            # [default 0.5]

# GPS projection when the map does not give one (no map, or an HdMap without projection). Omit the block to
# wait for the map's. The map's own projection and origin always win.
# gps_origin: {projection: utm, latitude: 49.0, longitude: 8.4, altitude: 0.0}   # [-, deg, deg, m]

# One local filter per entry. Common keys:
#   name (required, unique), type (required: gps | odometry | imu | steering | road_height | points3d |
#   camera_points | camera_lines | pose | twist | gnss_heading), topic (required), queue_size [msgs, default 10000],
#   gate_probability: chi-square quantile of the Mahalanobis gate in [0, 1), 0 disables [default 0.999],
#   max_iterations: iterated linearization steps [1..20, default 1; 3 for camera_lines],
#   fault_exclusion: exclude the filter while inconsistent with the master [default true],
#   consistency_probability [default 0.999], exclusion_time [s, 2.0], readmission_time [s, 2.0], nis_window [s, 5.0].
#   Sensor latency (docs/NODE.md): time_offset [s, 0.0: measurement time = stamp + time_offset, so data
#   0.15 s older than their stamp are -0.15; in [-10, 10]], estimate_time_offset [false: estimate a correction d
#   online with the vehicle state], time_offset_stddev [s, 0.1: prior stddev of d, its mean is 0],
#   time_offset_bound [s, 0.5: |d| is clamped to it, >= time_offset_stddev], time_offset_process_noise
#   [s^2/s, 1e-6: random-walk density of d], time_offset_observability [0.95: a measurement informs d only where
#   its rate of change is significant at this chi-square probability; 0 = always, in [0, 1)].
#   Keep out_of_order_window > the largest latency + transport delay.
# Per type (defaults in brackets):
#   gps:      use_altitude [true in 3d, must be false in 2d], position_variance [m^2, 25.0: when the fix's
#             covariance_type is UNKNOWN], estimate_bias [false: estimate the receiver's slowly varying
#             position error (east, north, up) as Gauss-Markov states; without it a fix's error counts as
#             white, and 10 fixes a second of a 0.5 m error correlated over a minute make the estimate
#             overconfident], bias_stddev [m, 0.5: its stationary stddev], bias_time_constant [s, 60.0: its
#             correlation time], bias_bound [m, 5.0: clamp], velocity_topic [string, "" = off: the receiver's
#             ENU velocity as geometry_msgs/TwistWithCovarianceStamped (linear.x east, .y north, .z up [m/s],
#             frame = the antenna), fused horizontally (and vertically in 3d) by a local filter of its own named
#             <name>_velocity], velocity_variance [(m/s)^2, 0.01: where its covariance is zero]
#   odometry: use_speed [true], use_yaw_rate [true], use_lateral_velocity [false], speed_variance [(m/s)^2, 0.01],
#             yaw_rate_variance [(rad/s)^2, 0.001], lateral_velocity_variance [(m/s)^2, 0.01]
#             (variances used where the twist covariance is zero = unknown),
#             estimate_scale [false: estimate the speed scale error s online, v_measured = (1 + s) v; applies to
#             speed and lateral velocity; ~local_filters speed_scale], scale_stddev [0.02: prior stddev of s],
#             scale_bound [0.1: |s - prior| clamp, in [1e-6, 0.45]], scale_process_noise [1/s, 1e-8: random walk]
#             road_height_from_map [false; 3d: the wheels are on the road, so the map's road height under the
#             estimate (initialization.road_radius, road_polyline_types) is fused as base_link's height by a local
#             filter of its own, `<name>_road_height`], road_height_stddev [m, 0.1: the map's height error],
#             road_height_spacing [m, 5.0: travel between two fused heights; the map's error is correlated along
#             the road]
#   twist:    geometry_msgs/TwistWithCovarianceStamped of header.frame_id (TF to base_link): use_* and *_variance
#             as odometry (no estimate_scale)
#   imu:      use_yaw_rate [true], use_pitch_rate [true in 3d], use_longitudinal_accel [false], gravity [m/s^2,
#             9.80665], yaw_rate_variance [0.001], pitch_rate_variance [0.001], accel_variance [(m/s^2)^2, 0.05]
#             (where the covariance is zero), unmodelled_accel_variance [(m/s^2)^2, 0.5: the vehicle's own
#             acceleration, which no state holds, added to the specific-force variance],
#             estimate_gyro_bias [false: estimate the yaw-rate bias b online, r_measured = r + b; ~local_filters
#             gyro_bias], gyro_bias_stddev [rad/s, 0.01: prior stddev of b], gyro_bias_bound [rad/s, 0.1],
#             gyro_bias_process_noise [(rad/s)^2/s, 1e-9: random walk],
#             use_orientation_yaw [false], use_orientation_pitch [false, 3d only]: the absolute orientation
#             (ENU, REP-103/145; orientation_covariance[0] = -1 = none: such messages are dropped and counted),
#             yaw_offset [rad, 0.0, in [-2 pi, 2 pi]: added to the measured yaw, e.g. the magnetic declination],
#             orientation_variance [rad^2, 0.01: where the orientation variance is zero]
#   gnss_heading: dual-antenna heading as sensor_msgs/Imu orientation (yaw only, ENU yaw of base_link after
#             the TF mounting and yaw_offset [rad, 0.0: the antenna baseline's angle]), orientation_variance
#             [rad^2, 0.01]
#   pose:     geometry_msgs/PoseWithCovarianceStamped, the pose of base_link in header.frame_id (TF to map_frame):
#             use_x [true], use_y [true], use_z [true in 3d], use_yaw [true], use_pitch [true in 3d] (z and pitch
#             must be false in 2d), differential [false: true fuses the change between consecutive messages as
#             the mean body twist, x/y/z -> forward/lateral/vertical speed, yaw -> yaw rate, pitch -> pitch
#             rate], position_variance [m^2, 1.0] and orientation_variance [rad^2, 0.01] where the message's
#             variance is zero
#   Calibration seeds: ~save_time_offsets writes `calibration_seeds: {input: value}` beside the time offsets
#   (odometry: the scale factor 1 + s; imu: the bias [rad/s]); loaded over this file they are the priors.
#   steering, road_height: no options (variances from the message; road_height needs model 3d)
#   points3d: max_range [m, 60.0: landmarks this close to the sensor are association candidates when
#             map_id = 0], max_candidates [30]
#   camera_points, camera_lines: camera_info_topic (required), min_depth [m, 0.5], max_range [m, 60.0],
#             rectified [true: detections in the rectified image; false: in the raw image, rectified with the
#             CameraInfo's K, D, R, P (plumb_bob or rational_polynomial) before fusion, covariances propagated],
#             max_candidates [30]; camera_lines also polyline_types [list, []: all types] and
#             max_yaw_stddev [rad, 0 = never wait: lines wait while the heading stddev is larger, since a few
#             degrees match a detection to the wrong segment of a curved polyline and the update converges to
#             a wrong pose with a tight covariance; 0.02 after a GPS start, config/full_sensor_suite.yaml],
#             map_vertical_stddev, map_horizontal_stddev [m, 0: an exact map; the map's marking error relative
#             to the road under the car, common to a frame's lines, added to their R (docs/MODEL.md)]
inputs:
  - name: gps
    type: gps
    topic: gps/fix
    # time_offset: 0.0             # [s] e.g. -0.12 for fixes that describe the vehicle 0.12 s before their stamp
    # estimate_time_offset: false  # true: estimate the remaining offset online (~local_filters shows it)
    # time_offset_stddev: 0.1      # [s] prior stddev of that estimate
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
  - name: imu
    type: imu
    topic: imu/data
