# A map landmark measured as a 3D point by a 3D sensor (lidar, radar, stereo).
uint64 map_id                  # id of the map landmark; 0 = unknown, the localizer associates it
geometry_msgs/Point position   # [m] in the array's header.frame_id
float64[9] covariance          # [m^2] row-major 3x3
