#include "vmpc/robot/reflex.h"

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/field_list.h"

namespace vmpc::robot {
namespace {

ReflexOptions On(bool reopen = true) {
  ReflexOptions o;
  o.enabled = true;
  o.reopen = reopen;
  return o;
}

TEST(Reflex, TruthTable) {
  struct Row {
    bool enabled, reopen, closed_before;
    double z_norm;
    bool grasping, want_closed;
  };
  const Row rows[] = {
      // off: always open
      {false, true, false, 0.05, false, false},
      {false, true, false, 0.9, true, false},
      // low: close, whatever the state
      {true, true, false, 0.10, false, true},
      {true, true, true, 0.10, true, true},
      {true, false, false, 0.14, false, true},
      // at or above the threshold, open: stay open
      {true, true, false, 0.15, false, false},
      {true, true, false, 0.80, false, false},
      // above, closed, nothing held, reopen: open
      {true, true, true, 0.50, false, false},
      // above, closed, holding: keep closed
      {true, true, true, 0.50, true, true},
      // above, closed, nothing held, no reopen: keep closed
      {true, false, true, 0.50, false, true},
  };
  for (const Row& r : rows) {
    ReflexOptions o = On(r.reopen);
    o.enabled = r.enabled;
    GraspReflex reflex(o);
    if (r.closed_before) reflex.Update(0.0, false);  // drive it closed first
    EXPECT_EQ(reflex.Update(r.z_norm, r.grasping), r.want_closed)
        << "enabled=" << r.enabled << " reopen=" << r.reopen << " closed_before=" << r.closed_before
        << " z_norm=" << r.z_norm << " grasping=" << r.grasping;
  }
}

TEST(Reflex, BadThreshold) {
  ReflexOptions o = On();
  o.zthresh = 1.5;
  try {
    GraspReflex r(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "reflex.zthresh must be in (0, 1), got 1.5");
  }
}

TEST(Reflex, TheOptionsRoundTripThroughTheirFieldList) {
  ReflexOptions o;
  o.enabled = true;
  o.zthresh = 0.25;
  o.reopen = false;
  vmpc::testing::ExpectFieldListRoundTrip(o, "reflex.zthresh", "reflex.zthres");
}

}  // namespace
}  // namespace vmpc::robot
