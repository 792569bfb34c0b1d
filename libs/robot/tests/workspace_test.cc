#include "vmpc/robot/workspace.h"

#include <gtest/gtest.h>

#include "vmpc/core/error.h"

namespace vmpc::robot {
namespace {

TEST(Workspace, ApplyClipsActionThenTarget) {
  Workspace ws;
  ws.low = {-0.1, -0.1, 0.0, -1.0};
  ws.high = {0.1, 0.1, 0.2, 1.0};
  ws.action_low = {-0.05, -0.05, -0.1, -0.5};
  ws.action_high = {0.05, 0.05, 0.1, 0.5};
  // the action is clipped to its bounds first ...
  Target t = ws.Apply({0.0, 0.0, 0.1, 0.0}, {0.3, -0.02, 0.0, 0.9});
  EXPECT_DOUBLE_EQ(t[0], 0.05);
  EXPECT_DOUBLE_EQ(t[1], -0.02);
  EXPECT_DOUBLE_EQ(t[3], 0.5);
  // ... then the target to the box
  t = ws.Apply({0.08, -0.09, 0.19, 0.9}, {0.05, -0.05, 0.1, 0.5});
  EXPECT_DOUBLE_EQ(t[0], 0.1);
  EXPECT_DOUBLE_EQ(t[1], -0.1);
  EXPECT_DOUBLE_EQ(t[2], 0.2);
  EXPECT_DOUBLE_EQ(t[3], 1.0);
  EXPECT_TRUE(ws.Contains(t));
  EXPECT_FALSE(ws.Contains({0.2, 0, 0, 0}));
  // the executed action: clipped to the action bounds only
  const auto a = ws.ClipAction({0.3, -0.02, -0.4, 0.9});
  EXPECT_EQ(a, (std::array<double, 4>{0.05, -0.02, -0.1, 0.5}));
}

TEST(Workspace, NormalizedHeight) {
  Workspace ws;
  ws.low[2] = 0.02;
  ws.high[2] = 0.22;
  EXPECT_DOUBLE_EQ(ws.NormalizedHeight(0.02), 0.0);
  EXPECT_DOUBLE_EQ(ws.NormalizedHeight(0.12), 0.5);
  EXPECT_DOUBLE_EQ(ws.Normalize({0, 0, 0.22, 0})[2], 1.0);
}

TEST(Workspace, ValidateNamesTheAxis) {
  Workspace ws;
  ws.low[1] = 0.3;
  try {
    ws.Validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "workspace y: low (0.3) must be below high (0.2)");
  }
}

}  // namespace
}  // namespace vmpc::robot
