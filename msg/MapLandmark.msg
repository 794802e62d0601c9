uint64 id
string type                    # traffic_sign, traffic_light, pole, ...
string subtype
geometry_msgs/Point position   # [m] map frame
