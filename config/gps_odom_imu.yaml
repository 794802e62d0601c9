# GPS + wheel odometry + IMU (no map needed): loaded over config/default.yaml; every key is documented there.
# Topic names are the simulator's (common relative names); remap them in the launch file for a vehicle.
model: 3d
vehicle_profile: auto       # no steering input: skid profile (yaw rate from odometry and IMU)
initialization:
  mode: gps
map:
  source: topic             # no map is needed; a latched `map` is used (and its projection) if one appears
# Without a map the GPS needs a projection: the demo town's origin (config/simulator.yaml). Set your own.
gps_origin: {projection: utm, latitude: 49.02, longitude: 8.43, altitude: 0.0}
inputs:
  - name: gps
    type: gps
    topic: gps/fix
    position_variance: 1.0  # [m^2] only used when the fix has no covariance
    # time_offset: -0.1          # [s] a GNSS receiver's fix latency, when known (docs/NODE.md) [default 0.0]
    # estimate_time_offset: true # estimate it online: needs turns and speed changes [default false]
  - name: wheel_odometry
    type: odometry
    topic: wheel/odom
    use_speed: true
    use_yaw_rate: true
    use_lateral_velocity: true   # a car does not slide sideways: lateral speed 0
  - name: imu
    type: imu
    topic: imu/data
    use_yaw_rate: true
    use_pitch_rate: true
    # The specific force's x component is g sin(alpha) + dv/dt, and no state holds dv/dt: on a vehicle that
    # speeds up and brakes it reads each acceleration as a climb (docs/NODE.md, `use_longitudinal_accel`).
    use_longitudinal_accel: false
