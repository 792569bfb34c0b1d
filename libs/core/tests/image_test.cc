#include "vmpc/core/image.h"

#include <gtest/gtest.h>

#include "vmpc/testing/error_of.h"

namespace vmpc {
namespace {

TEST(Image, IsFilledRowMajorRgb) {
  Image img(2, 3, {10, 20, 30});
  ASSERT_EQ(img.rgb.size(), 18u);
  img.at(1, 2)[0] = 99;
  EXPECT_EQ(img.rgb[(1 * 3 + 2) * 3], 99);
  EXPECT_EQ(img.at(0, 1)[2], 30);
  const std::uint8_t buf[] = {1, 2, 3, 4, 5, 6};
  const Image copy = Image::FromRgb(1, 2, buf);
  EXPECT_EQ(copy.at(0, 1)[0], 4);
  EXPECT_EQ(copy.height, 1);
  EXPECT_EQ(copy.width, 2);
}

TEST(Image, ANegativeSizeIsAnError) {
  EXPECT_EQ(testing::ErrorOf([] { Image(-1, 3); }), "image size must be >= 0, got -1×3");
}

}  // namespace
}  // namespace vmpc
