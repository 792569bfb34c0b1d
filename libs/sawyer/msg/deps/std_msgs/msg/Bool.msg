# Copy of the field list of std_msgs/Bool
bool data
