std_msgs/Header header
float64 angle                  # [rad] front wheel angle phi, positive to the left
float64 variance               # [rad^2]
