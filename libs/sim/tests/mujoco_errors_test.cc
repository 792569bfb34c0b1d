#include "vmpc/sim/mujoco_errors.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "vmpc/core/error.h"

namespace vmpc::sim {
namespace {

TEST(MujocoErrors, ThrowInsteadOfExiting) {
  InstallMujocoHandlers();
  char error[256] = "";
  // A malformed model makes MuJoCo report through its error buffer, not
  // mju_error; mju_error itself must throw rather than exit.
  EXPECT_EQ(mj_loadXML("/nonexistent/model.xml", nullptr, error, sizeof(error)), nullptr);
  try {
    mju_error("boom");
    FAIL() << "mju_error returned";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "MuJoCo error: boom");
  }
}

}  // namespace
}  // namespace vmpc::sim
