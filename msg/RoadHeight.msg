# Road height change h measured at distance d ahead of base_link (paper eq 10).
std_msgs/Header header
float64 distance               # [m] d
float64 height                 # [m] h, positive when the road ahead is higher
float64 variance               # [m^2]
