# Copy of the field list of geometry_msgs/Point
float64 x
float64 y
float64 z
