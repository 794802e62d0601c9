std_msgs/Header header         # frame_id: the sensor frame; TF base_link -> frame must exist
PointDetection[] detections
