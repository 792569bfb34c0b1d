# Copy of the field list of geometry_msgs/Wrench
Vector3 force
Vector3 torque
