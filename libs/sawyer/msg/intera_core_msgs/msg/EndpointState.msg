# Intera 5.x end-effector state on /robot/limb/right/endpoint_state (docs/design.md section 2).
Header header
geometry_msgs/Pose pose
geometry_msgs/Twist twist
geometry_msgs/Wrench wrench
bool valid
