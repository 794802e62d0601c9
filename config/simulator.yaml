# Scenario simulator (nodes/simulator). Every key with its unit and default; docs/SIMULATOR.md explains the models.
# Override any key as a private parameter (rosrun dkff_localization simulator _duration:=10 _seed:=2), with
# ~config_file (a YAML merged over this one), or with <rosparam> in a launch file. Unknown keys are an error.

seed: 1                 # RNG seed; same seed + same parameters = same run. Each sensor has its own stream. [default 1]
duration: 60.0          # [s] simulated drive length; the node exits afterwards. [default 60.0]
start_time_s: 1000.0    # [s] ROS time of the first /clock and stamp (t = 0 of the drive). [default 1000.0]
rate_factor: 5.0        # simulated seconds per wall second; 0 = as fast as possible. [default 5.0]
clock_hz: 100.0         # [Hz] /clock ticks (extra clock messages are sent with every measurement). [default 100.0]
start_delay_s: 1.0      # [s] wall time to wait (clock at start_time_s) so subscribers can connect. [default 1.0]
base_frame: base_link   # vehicle frame: parent of the sensor frames on /tf_static. [default base_link]

map:
  file: maps/demo_town.osm        # Lanelet2 .osm (routing needs lanelets); relative = to the package. [default maps/demo_town.osm]
  projection: utm                 # utm | local_cartesian (how WGS84 maps onto the map frame). [default utm]
  origin: {latitude: 49.02, longitude: 8.43, altitude: 0.0}   # [deg, deg, m] map origin. [default 49.02, 8.43, 0.0]
  # ElevationProfile file the map's own heights were made with; the road surface then follows it exactly
  # instead of interpolating the map heights. "" = use the map heights. [default maps/demo_town_elevation.yaml]
  base_elevation_file: maps/demo_town_elevation.yaml
  # The map's height error (simulate_bag and the evaluation write the map with it; the road, the markings and
  # the landmarks keep their true heights): a smooth random field of this stddev [m] and correlation length
  # [m]. [default 0.0, 30.0]
  height_error_m: 0.0
  height_error_length_m: 30.0

# Extra hills (ElevationProfile dict, see docs/SIMULATOR.md) added to the road AND to the map the simulator
# observes; give the map server the same dict as its ~elevation parameter. {} = none. [default {}]
elevation: {}

route:
  start: auto           # start lanelet id, or auto (searched). [default auto]
  goal: auto            # goal lanelet id, or auto (the one giving the longest loop/path). [default auto]
  loop: true            # drive start -> goal -> start, repeated for the whole duration. [default true]
  min_loop_m: 300.0     # [m] with auto: shorter loops lose against the longest open path. [default 300.0]
  smoothing_m: 1.0      # [m] Gaussian smoothing of the centreline (sigma) so curvature is continuous. [default 1.0]

vehicle:
  wheelbase_m: 2.8              # [m] L of the bicycle model (steering phi = atan(L kappa)). [default 2.8]
  speed_mps: 10.0               # [m/s] cruise speed. [default 10.0]
  initial_speed_mps: null       # [m/s] speed at t = 0; null = cruise (limited by the curve). [default null]
  max_lateral_accel_mps2: 2.0   # [m/s^2] curves are driven at v <= sqrt(a / |kappa|). [default 2.0]
  accel_mps2: 1.0               # [m/s^2] acceleration limit. [default 1.0]
  decel_mps2: 2.0               # [m/s^2] braking limit (also before the end of an open route). [default 2.0]
  speed_changes: []             # list of {at_m: distance along the route [m], speed_mps: new cruise [m/s]}. [default []]
  model: path                   # path: rides the centreline exactly (yaw rate kappa v, steering atan(L kappa));
                                # bicycle: a kinematic bicycle steered along it by controllers, with understeer
                                # and side slip (docs/SIMULATOR.md "Realistic scenario"). [default path]
  stops: []                     # bicycle: list of {at_m [m], duration_s [s]}: brake to a standstill there and wait. [default []]
  bicycle:
    lookahead_min_m: 3.0        # [m] pure-pursuit lookahead, at least this. [default 3.0]
    lookahead_time_s: 0.6       # [s] ... and this times the speed. [default 0.6]
    steering_rate_limit_radps: 0.6   # [rad/s] the wheel angle changes at most this fast. [default 0.6]
    steering_time_constant_s: 0.1    # [s] first-order lag of the wheel angle behind the command. [default 0.1]
    max_steering_rad: 0.7       # [rad] wheel angle limit. [default 0.7]
    understeer_k_s2pm2: 0.002   # [s^2/m^2] K of r = v tan(delta) / (L (1 + K v^2)). [default 0.002]
    slip_rad_per_mps2: 0.004    # [rad/(m/s^2)] rear-axle side slip angle per lateral acceleration, outwards. [default 0.004]
    step_s: 0.005               # [s] integration step. [default 0.005]

sensors:
  gps:
    enabled: true
    rate_hz: 10.0                 # [Hz] [default 10.0]
    latency_s: 0.0                # [s] delivery delay after the stamp. [default 0.0]
    stamp_latency_s: 0.0          # [s] stale data: stamped this much after the instant the fix describes
                                  # (stamped at reception; docs/NODE.md). Every sensor has it. [default 0.0]
    frame_id: gps                 # [default gps]
    mount: {xyz: [1.0, 0.0, 1.8], rpy: [0.0, 0.0, 0.0]}   # [m], [rad] base_link -> gps. [default as shown]
    sigma_horizontal_m: 0.5       # [m] white noise per horizontal axis. [default 0.5]
    sigma_vertical_m: 1.0         # [m] white noise, up. [default 1.0]
    bias_m: [0.0, 0.0, 0.0]       # [m] constant offset in the map frame (east, north, up). [default 0]
    outages_s: []                 # [[start, end], ...] [s] since the drive began: no fixes inside. [default []]
    stamp_lead_s: 0.0             # [s] stamped this much BEFORE the instant the fix describes (the fix describes
                                  # stamp + stamp_lead_s); every sensor has it; 0 if stamp_latency_s > 0. [default 0.0]
    markov_sigma_horizontal_m: 0.0   # [m] Gauss-Markov error per horizontal axis, on top of the white noise. [default 0.0]
    markov_sigma_vertical_m: 0.0     # [m] the same, up. [default 0.0]
    markov_time_constant_s: 45.0     # [s] its correlation time. [default 45.0]
    covariance_includes_markov: true # the fix covariance is white + Gauss-Markov variance (else white only). [default true]
  wheel_odometry:
    enabled: true
    rate_hz: 50.0                 # [Hz] [default 50.0]
    latency_s: 0.0                # [s] [default 0.0]
    frame_id: odom                # header frame of wheel/odom and parent of the odom -> base_link TF. [default odom]
    child_frame_id: base_link     # [default base_link]
    sigma_speed_mps: 0.05         # [m/s] white noise on the speed. [default 0.05]
    speed_scale_error: 0.0        # relative scale error (0.01 = reads 1 % fast). [default 0.0]
    speed_scale_error_range: null # [low, high]: draw the scale error per drive (uniform) instead. [default null]
    sigma_yaw_rate_radps: 0.005   # [rad/s] white noise on the yaw rate. [default 0.005]
    yaw_rate_bias_radps: 0.0      # [rad/s] constant bias. [default 0.0]
  imu:
    enabled: true
    rate_hz: 100.0                # [Hz] [default 100.0]
    latency_s: 0.0                # [s] [default 0.0]
    frame_id: imu                 # [default imu]
    mount: {xyz: [0.0, 0.0, 0.3], rpy: [0.0, 0.0, 0.0]}   # [m], [rad] base_link -> imu. [default as shown]
    sigma_gyro_radps: 0.002       # [rad/s] white noise per axis. [default 0.002]
    gyro_bias_radps: [0.0, 0.0, 0.0]     # [rad/s] bias at the start. [default 0]
    gyro_bias_random_walk_radps_per_sqrt_s: 0.0   # [rad/s/sqrt(s)] the bias drifts as a random walk. [default 0.0]
    sigma_accel_mps2: 0.05        # [m/s^2] white noise per axis. [default 0.05]
    accel_bias_mps2: [0.0, 0.0, 0.0]     # [m/s^2] constant bias. [default 0]
  steering:
    enabled: true
    rate_hz: 50.0                 # [Hz] [default 50.0]
    latency_s: 0.0                # [s] [default 0.0]
    frame_id: base_link           # [default base_link]
    sigma_rad: 0.002              # [rad] white noise on the front wheel angle. [default 0.002]
    bias_rad: 0.0                 # [rad] constant bias. [default 0.0]
  road_height:
    enabled: true
    rate_hz: 10.0                 # [Hz] [default 10.0]
    latency_s: 0.0                # [s] [default 0.0]
    frame_id: base_link           # [default base_link]
    # [m] d: measured this far ahead along the road. Eq 10 holds while the vertical curvature is one clothoid
    # over [0, d]; the demo town's hills change it within 10 m transitions, so at d = 20 m the local
    # (c0, c1) model misses the true height by 0.14 m rms (max 0.43 m) against sigma 0.05 m and the
    # localizer gates and excludes the input; at 10 m by 0.012 m rms (max 0.041 m). [default 20.0]
    distance_m: 10.0
    sigma_m: 0.05                 # [m] white noise on h. [default 0.05]
  lidar:                          # any 3D sensor: landmark positions in its own frame
    enabled: true
    rate_hz: 10.0                 # [Hz] [default 10.0]
    latency_s: 0.0                # [s] [default 0.0]
    frame_id: lidar               # [default lidar]
    mount: {xyz: [1.2, 0.0, 1.9], rpy: [0.0, 0.0, 0.0]}   # [m], [rad] base_link -> lidar. [default as shown]
    types: [traffic_sign, traffic_light, pole]   # landmark types it detects. [default as shown]
    min_range_m: 1.0              # [m] [default 1.0]
    max_range_m: 50.0             # [m] [default 50.0]
    horizontal_fov_deg: 360.0     # [deg] centred on the sensor's x axis. [default 360.0]
    sigma_m: [0.1, 0.1, 0.1]      # [m] white noise per sensor axis. [default 0.1 each]
    sigma_per_m: 0.0              # [m/m] sigma grows by this per metre of range. [default 0.0]
    map_id_given: true            # false: map_id = 0, the localizer associates. [default true]
    miss_probability: 0.05        # each true detection is dropped with this probability. [default 0.05]
    false_rate: 0.1               # mean number of false detections per message (Poisson). [default 0.1]
    false_detection_map_id: zero  # zero | random (a wrong id of a map landmark). [default zero]
  camera:                         # rectified mono camera; CameraInfo, image points and Hesse lines per frame
    enabled: true
    rate_hz: 10.0                 # [Hz] [default 10.0]
    latency_s: 0.0                # [s] [default 0.0]
    stamp_latency_s: 0.0          # [s] exposure -> stamp (a pipeline stamping on output). [default 0.0]
    frame_id: camera              # body-like camera frame (x forward). [default camera]
    optical_frame_id: camera_optical   # z forward, x right, y down; header of all camera topics. [default camera_optical]
    mount: {xyz: [1.5, 0.0, 1.4], rpy: [0.0, 0.05, 0.0]}  # [m], [rad]; pitch 0.05 = tilted 2.9 deg down. [default as shown]
    width: 1280                   # [px] [default 1280]
    height: 720                   # [px] [default 720]
    fx: 1000.0                    # [px] [default 1000.0]
    fy: 1000.0                    # [px] [default 1000.0]
    cx: 640.0                     # [px] principal point; null = width / 2. [default 640.0]
    cy: 360.0                     # [px] null = height / 2. [default 360.0]
    min_depth_m: 1.0              # [m] nothing nearer than this (optical z) is seen. [default 1.0]
    points:                       # camera/landmarks: image points of map landmarks
      enabled: true
      types: [traffic_sign, traffic_light, pole]   # [default as shown]
      max_range_m: 80.0           # [m] [default 80.0]
      noise_model: constant       # constant: sigma_px; distance: sigma_px * d / reference_distance_m. [default constant]
      sigma_px: 2.0               # [px] per image axis (paper: 10 with noise_model distance). [default 2.0]
      reference_distance_m: 20.0  # [m] distance at which the distance model has sigma_px. [default 20.0]
      map_id_given: true          # [default true]
      miss_probability: 0.05      # [default 0.05]
      false_rate: 0.1             # mean false points per frame (uniform in the image). [default 0.1]
      false_detection_map_id: zero   # zero | random. [default zero]
    lines:                        # camera/lane_lines: Hesse lines of map polyline segments in view
      enabled: true
      types: [line_thin, line_thick, stop_line]   # polyline types it detects. [default as shown]
      max_range_m: 40.0           # [m] segments are clipped to this depth. [default 40.0]
      min_length_px: 10.0         # [px] shorter visible segments are not reported. [default 10.0]
      noise_model: hesse          # hesse: noise on rho and gamma; endpoints: noise on the segment ends. [default hesse]
      sigma_rho_px: 2.0           # [px] (paper: 5). [default 2.0]
      sigma_gamma_rad: 0.005      # [rad] [default 0.005]
      sigma_endpoint_px: 2.0      # [px] along the line (hesse) or per axis (endpoints). [default 2.0]
      endpoints_given: true       # false: endpoints all 0 (unknown). [default true]
      map_id_given: true          # [default true]
      miss_probability: 0.05      # [default 0.05]
      false_rate: 0.1             # mean false lines per frame (lower image half). [default 0.1]
      false_detection_map_id: zero   # zero | random. [default zero]
  ground_truth:
    enabled: true
    rate_hz: 50.0                 # [Hz] ground_truth/odom. [default 50.0]
    frame_id: map                 # [default map]
    child_frame_id: base_link     # [default base_link]
