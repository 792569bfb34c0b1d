# WSG-50 ROS driver (wsg_50_common) goal on /wsg_50_driver/goal_position:
# mode "move", pos in mm, speed in mm/s.
string mode
float32 pos
float32 speed
