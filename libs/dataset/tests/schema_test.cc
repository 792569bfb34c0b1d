#include "vmpc/dataset/schema.h"

#include <gtest/gtest.h>

#include "fixtures.h"
#include "vmpc/core/error.h"

namespace vmpc::dataset {
namespace {

TEST(Schema, FieldsAreDeclaredOnceInFileOrder) {
  std::vector<std::string> names;
  for (const auto& f : Fields()) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"images", "actions", "states", "gripper_closed", "obj_pixels", "obj_poses"}));
  const Dims d{31, 2, 48, 64, 3};
  EXPECT_EQ(ShapeString(Fields()[0].shape(d)), "31×2×48×64×3");
  EXPECT_EQ(ShapeString(Fields()[1].shape(d)), "30×4");
  EXPECT_EQ(ShapeString(Fields()[4].shape(d)), "31×2×3×2");
  EXPECT_EQ(ShapeString(Fields()[5].shape(d)), "31×3×7");
}

TEST(Schema, FileNames) {
  EXPECT_EQ(TrajectoryFileName(42), "traj_000042.h5");
  EXPECT_EQ(TrajectoryIndexFromName("traj_000042.h5"), 42);
  EXPECT_EQ(TrajectoryIndexFromName("traj_1234567.h5"), 1234567);
  EXPECT_EQ(TrajectoryIndexFromName("traj_42.h5"), -1);
  EXPECT_EQ(TrajectoryIndexFromName(".traj_000042.h5.partial-12"), -1);
  EXPECT_EQ(TrajectoryIndexFromName("traj_00004x.h5"), -1);
}

TEST(Schema, ValidateNamesFieldAndExpectedShape) {
  Trajectory t = SynthTrajectory(testing::TinySynth(), 0);
  EXPECT_NO_THROW(ValidateTrajectory(t, "t"));
  t.actions.pop_back();
  try {
    ValidateTrajectory(t, "traj 0");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "traj 0: field 'actions' has 119 values, expected 120 (30×4)");
  }
}

}  // namespace
}  // namespace vmpc::dataset
