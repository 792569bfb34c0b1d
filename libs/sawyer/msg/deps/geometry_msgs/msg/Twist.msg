# Copy of the field list of geometry_msgs/Twist
Vector3 linear
Vector3 angular
