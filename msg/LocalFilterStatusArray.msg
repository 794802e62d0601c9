std_msgs/Header header
LocalFilterStatus[] filters
