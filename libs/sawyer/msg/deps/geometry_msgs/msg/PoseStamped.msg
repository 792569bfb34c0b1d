# Copy of the field list of geometry_msgs/PoseStamped
std_msgs/Header header
Pose pose
