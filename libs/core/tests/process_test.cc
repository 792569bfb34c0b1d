#include "vmpc/core/process.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc {
namespace {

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
