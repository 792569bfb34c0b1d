#include "vmpc/sim/mujoco_errors.h"

#include <mujoco/mujoco.h>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"

namespace vmpc::sim {
namespace {

void MujocoError(const char* message) { Fail("MuJoCo error: ", message); }

void MujocoWarning(const char* message) { Logger("mujoco")->warn("{}", message); }

}  // namespace

void InstallMujocoHandlers() {
  mju_user_error = MujocoError;
  mju_user_warning = MujocoWarning;
}

}  // namespace vmpc::sim
