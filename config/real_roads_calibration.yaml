# Online calibration keys of the realistic evaluation (scripts/evaluate_real_roads --calibration): merged into
# the inputs of config/real_roads_*.yaml by input name (keys added, the rest of each input kept).
inputs:
  - name: wheel_odometry
    estimate_scale: true         # odometry speed scale factor as a state
    scale_stddev: 0.02           # prior standard deviation of the scale factor
  - name: imu
    estimate_gyro_bias: true     # IMU yaw-rate bias as a state
    gyro_bias_stddev: 0.01       # [rad/s] prior standard deviation
  - name: gps
    estimate_bias: true          # the receiver's slowly varying position error as Gauss-Markov states
    bias_stddev: 0.5             # [m] its stationary stddev
    bias_time_constant: 60.0     # [s] its correlation time
