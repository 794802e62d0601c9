std_msgs/Header header         # frame_id: the camera optical frame; stamp: exposure time
ImageLine[] lines
