# Intera 5.x joint command (field list from docs/design.md section 2).  vmpc streams it
# in POSITION_MODE on /robot/limb/right/joint_command.
Header header
int32 mode
string[] names
float64[] position
float64[] velocity
float64[] acceleration
float64[] effort
int32 POSITION_MODE=1
int32 VELOCITY_MODE=2
int32 TORQUE_MODE=3
int32 TRAJECTORY_MODE=4
