// The ROS message types of the robot's software, shared by the backend, the
// fake Sawyer and the tests: /robot/state's type follows VMPC_INTERA_VERSION
// (CMake: AssemblyState up to Intera 5.2, RobotAssemblyState from 5.3), and
// both released WSG-50 driver versions' Status are compiled in, each in a
// namespace of its own (wsg_50_common_legacy, wsg_50_common_current; see
// msg/wsg_50_common/README.md), for sawyer.gripper.driver to pick at run time.
#pragma once

#include <wsg_50_common/Cmd.h>
#include <wsg_50_common_current/Status.h>
#include <wsg_50_common_legacy/Status.h>

#if VMPC_INTERA_ROBOT_ASSEMBLY_STATE
#include <intera_core_msgs/RobotAssemblyState.h>
namespace vmpc::sawyer {
using RobotStateMsg = intera_core_msgs::RobotAssemblyState;
}
#else
#include <intera_core_msgs/AssemblyState.h>
namespace vmpc::sawyer {
using RobotStateMsg = intera_core_msgs::AssemblyState;
}
#endif
