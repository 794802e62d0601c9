# A map landmark seen by a mono camera, in the rectified image.
uint64 map_id                  # id of the map landmark; 0 = unknown, the localizer associates it
float64 u                      # [px] column
float64 v                      # [px] row
float64[4] covariance          # [px^2] row-major 2x2
