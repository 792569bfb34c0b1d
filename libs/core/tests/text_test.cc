#include "vmpc/core/text.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

namespace vmpc {
namespace {

TEST(ListString, IsAConfigList) {
  EXPECT_EQ(ListString(std::vector<int64_t>{8, 16, 32}), "[8, 16, 32]");
  EXPECT_EQ(ListString(std::vector<int64_t>{}), "[]");
  EXPECT_EQ(ListString(std::array<float, 2>{0.1f, -2.5f}), "[0.100000001, -2.5]");
  EXPECT_EQ(ListString(std::array<double, 1>{1.0 / 3}, 3), "[0.333]");
}

}  // namespace
}  // namespace vmpc
