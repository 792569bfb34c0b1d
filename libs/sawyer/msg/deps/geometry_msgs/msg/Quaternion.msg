# Copy of the field list of geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
