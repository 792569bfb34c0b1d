# Copy of the field list of geometry_msgs/Vector3
float64 x
float64 y
float64 z
