#include "vmpc/core/process.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/temp_dir.h"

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
  opts.num_threads = 100000;  // once spawned ~1,000 threads
  try {
    SetUpProcess(opts);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "threads must be in [0, 256] (0 = one per core), got 100000");
  }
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

// Arguments reach the program as they are: no shell sees the quotes or the
// command substitution (the benchmark's --out once went through std::system).
TEST(Process, RunProgramPassesArgumentsWithoutAShell) {
  testing::TempDir dir;
  const std::string odd = dir.path() + "/a'$(echo x)' \"`echo y`\" b";  // a shell would substitute x and y
  EXPECT_EQ(RunProgram({"/usr/bin/touch", odd}), 0);
  EXPECT_TRUE(std::filesystem::exists(odd));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
  EXPECT_EQ(RunProgram({"/bin/sh", "-c", "exit 3"}), 3);
  EXPECT_EQ(RunProgram({"/bin/sh", "-c", "kill -TERM $$"}), 128 + 15);
  try {
    RunProgram({dir.path() + "/no-such-program"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), ("cannot start " + dir.path() + "/no-such-program: No such file or directory").c_str());
  }
  EXPECT_FALSE(ExecutableDir().empty());
}

}  // namespace
}  // namespace vmpc
