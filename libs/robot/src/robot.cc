#include "vmpc/robot/robot.h"

namespace vmpc::robot {

const char* StatusName(StepStatus status) {
  switch (status) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kIkFailed: return "ik_failed";
    case StepStatus::kStaleCamera: return "stale_camera";
    case StepStatus::kDisabled: return "disabled";
    case StepStatus::kStopped: return "stopped";
    case StepStatus::kConnectionLost: return "connection_lost";
    case StepStatus::kCollision: return "collision";
  }
  return "unknown";
}

}  // namespace vmpc::robot
