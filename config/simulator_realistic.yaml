# The realistic scenario (docs/SIMULATOR.md "Realistic scenario"): merged over config/simulator.yaml, used by
# scripts/evaluate_real_roads and test/python/test_real_roads.py. Errors a real car's sensors have and the
# simulator's defaults do not: a driven bicycle with understeer and side slip, a slow odometry, a gyro bias,
# a GPS with a wandering error whose fixes are stamped before the instant they describe, lane lines fitted to
# noisy segment endpoints, detections without map ids, misses and clutter. Every key is in simulator.yaml.
duration: 90.0                  # [s] capped to the route: the evaluation ends a drive 3 s after the stop
map:
  height_error_m: 0.05          # [m] the map's heights are a survey's: a smooth error the localizer's map has
  height_error_length_m: 50.0   # [m] and the true road, markings and landmarks do not
vehicle:
  model: bicycle                # driven by steering and speed controllers (not the filter's own model)
  speed_mps: 8.0                # [m/s] cruise on straights
  initial_speed_mps: 0.0        # from a standstill
  max_lateral_accel_mps2: 2.5   # [m/s^2] a 5 m turn at 3.5 m/s (yaw rate 0.7 rad/s)
  accel_mps2: 1.2
  decel_mps2: 2.0
  stops: [{at_m: 70.0, duration_s: 4.0}]   # a stop line 70 m into the drive
  bicycle:
    steering_rate_limit_radps: 0.6
    steering_time_constant_s: 0.15
    understeer_k_s2pm2: 0.003   # r = v tan(delta) / (L (1 + K v^2)): 5 % less yaw rate at 4 m/s
    slip_rad_per_mps2: 0.006    # rear axle side slip 0.019 rad outwards at 3.2 m/s^2
sensors:
  gps:
    sigma_horizontal_m: 0.4     # [m] white, per axis
    markov_sigma_horizontal_m: 0.21   # [m] per axis: 0.3 m horizontal, wandering
    markov_sigma_vertical_m: 0.4
    markov_time_constant_s: 45.0
    stamp_lead_s: 0.12          # the fix describes the car 0.12 s AFTER its stamp (localizer time_offset +0.12)
  wheel_odometry:
    speed_scale_error: -0.009   # reads 0.9 % slow (speed_scale_error_range: [-0.01, -0.005] draws one per drive)
    sigma_speed_mps: 0.03
    sigma_yaw_rate_radps: 0.01
  imu:
    sigma_gyro_radps: 0.003
    gyro_bias_radps: [0.0, 0.0, 0.003]
    gyro_bias_random_walk_radps_per_sqrt_s: 1.0e-5
    sigma_accel_mps2: 0.1
  steering:
    sigma_rad: 0.003
  road_height:
    enabled: false
  lidar:
    max_range_m: 40.0
    sigma_m: [0.15, 0.15, 0.15]
    sigma_per_m: 0.005
    map_id_given: false         # a real detector does not know the map element: the localizer associates
    miss_probability: 0.15
    false_rate: 0.3
  camera:
    points:
      enabled: false
    lines:
      noise_model: endpoints    # noisy segment ends, (rho, gamma) and its full 2x2 covariance fitted from them
      sigma_endpoint_px: 2.0
      map_id_given: false
      miss_probability: 0.1
      false_rate: 0.5
