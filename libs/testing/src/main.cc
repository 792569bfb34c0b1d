// GoogleTest main for vmpc's test binaries: quiet logs, MuJoCo handlers that throw.
#include <gtest/gtest.h>

#include "vmpc/core/log.h"
#include "vmpc/core/process.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  vmpc::ProcessOptions opts;
  opts.log_level = "warn";
  vmpc::SetUpProcess(opts);
  return RUN_ALL_TESTS();
}
