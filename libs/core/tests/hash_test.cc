#include "vmpc/core/hash.h"

#include <gtest/gtest.h>

namespace vmpc {
namespace {

TEST(Hash, KnownFnv1aValues) {
  EXPECT_EQ(Fnv1a64(""), 14695981039346656037ULL);
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");
  EXPECT_NE(Fnv1a64Hex("traj_000001.h5"), Fnv1a64Hex("traj_000002.h5"));
}

}  // namespace
}  // namespace vmpc
