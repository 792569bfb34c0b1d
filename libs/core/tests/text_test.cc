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

TEST(Fixed, HasTheDigitsAsked) {
  EXPECT_EQ(Fixed(1.23456), "1.235");
  EXPECT_EQ(Fixed(-0.5, 5), "-0.50000");
  EXPECT_EQ(Fixed(2, 0), "2");
}

}  // namespace
}  // namespace vmpc
