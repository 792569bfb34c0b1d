# Copy of the field list of geometry_msgs/Pose
Point position
Quaternion orientation
