# The map elements the localizer matches against.
std_msgs/Header header         # frame_id: the map frame
string projection              # "utm" or "local_cartesian": how WGS84 maps onto this frame
float64 origin_latitude        # [deg]
float64 origin_longitude       # [deg]
float64 origin_altitude        # [m]
MapPolyline[] polylines
MapLandmark[] landmarks
