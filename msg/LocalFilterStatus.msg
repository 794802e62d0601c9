# State of one local filter of the decentralized Kalman filter (one per configured input).
string name                    # input name from the `inputs` parameter
string type                    # input type (gps, odometry, imu, steering, road_height, points3d, camera_points, camera_lines,
                               # pose, twist, gnss_heading, gps_velocity, map_road_height)
time last_stamp                # stamp of the newest measurement fused
uint64 used                    # measurements fused so far
uint64 rejected_gate           # measurements rejected by the Mahalanobis gate
uint64 rejected_invalid        # messages or measurements dropped as invalid (NaN, bad covariance, frame, ...)
uint64 dropped_late            # measurements older than the out-of-order window
uint64 dropped_queue           # messages that never reached the localizer: gaps in the input's header.seq (a
                               # subscriber or publisher queue overflowed); 0 when the publisher leaves seq at 0
float64 nis                    # normalized innovation squared of the last update
float64 nis_average            # windowed average NIS divided by the measurement dimension (1 when consistent)
float64 consistency            # local-vs-master chi-square statistic of the last update
bool excluded                  # true while fault exclusion keeps this filter out of the fusion
float64 time_offset            # [s] applied time offset (fixed or estimated)
float64 time_offset_stddev     # [s] standard deviation of an online estimated offset; 0 when fixed
uint64 dropped_duplicate       # messages dropped as exact copies (stamp and content) of one within the window
uint64 waiting                 # map-relative measurements held back: the estimate too uncertain to associate them
uint64 reinitializations       # gps: re-initializations of the filter from this input's track
float64 speed_scale            # odometry: speed scale factor (measured / true speed), estimated with estimate_scale; 1 otherwise
float64 speed_scale_stddev     # its standard deviation; 0 when not estimated
float64 gyro_bias              # [rad/s] imu: yaw-rate bias (measured - true), estimated with estimate_gyro_bias; 0 otherwise
float64 gyro_bias_stddev       # [rad/s] its standard deviation; 0 when not estimated
uint64 no_map_candidate        # detections with map_id 0 and no map element in range to match at the estimate: not fused
