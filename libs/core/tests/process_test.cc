#include "vmpc/core/process.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "vmpc/core/error.h"

namespace vmpc {
namespace {

TEST(Process, UsesConfiguredThreads) {
  ProcessOptions opts;
  opts.num_threads = 1;
  EXPECT_EQ(SetUpProcess(opts), 1);
  opts.num_threads = 0;
  EXPECT_EQ(SetUpProcess(opts), CoreCount());
}

TEST(Process, NegativeThreadsIsAnError) {
  ProcessOptions opts;
  opts.num_threads = -2;
  EXPECT_THROW(SetUpProcess(opts), Error);
}

TEST(Process, MujocoErrorsThrowInsteadOfExiting) {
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
}  // namespace vmpc
