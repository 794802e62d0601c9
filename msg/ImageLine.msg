# A map polyline seen by a mono camera as a straight image segment,
#   (u - cx) cos(gamma) + (v - cy) sin(gamma) = rho, with cx, cy the principal point of the CameraInfo
uint64 map_id                  # id of the map polyline; 0 = unknown
float64 rho                    # [px], >= 0
float64 gamma                  # [rad] in (-pi, pi]
float64[4] covariance          # row-major 2x2 over (rho [px], gamma [rad])
float64[4] endpoints           # [px] u0 v0 u1 v1 of the detected segment; all 0 when unknown
