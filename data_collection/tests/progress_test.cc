#include "vmpc/data_collection/progress.h"

#include <gtest/gtest.h>

namespace vmpc::data_collection {
namespace {

TEST(Progress, FormatsBarRateAndEta) {
  EXPECT_EQ(FormatProgress(40, 100, 120.0, "traj"), "[########            ] 40/100  20.0 traj/min  ETA 3:00");
  EXPECT_EQ(FormatProgress(0, 10, 0.0, "traj"), "[                    ] 0/10  0.0 traj/min  ETA --:--");
  EXPECT_EQ(FormatProgress(10, 10, 30.0, "traj"), "[####################] 10/10  20.0 traj/min  ETA 0:00");
}

}  // namespace
}  // namespace vmpc::data_collection
