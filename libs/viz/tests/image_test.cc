#include "vmpc/viz/image.h"

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::viz {
namespace {

TEST(Image, TileLaysOutScaledCells) {
  Image red(2, 3, {255, 0, 0}), blue(2, 3, {0, 0, 255});
  TileOptions opts;
  opts.scale = 2;
  opts.pad = 1;
  opts.background = {9, 9, 9};
  const Image grid = Tile({{red, blue}, {blue}}, opts);
  EXPECT_EQ(grid.height, 2 * (4 + 1) + 1);
  EXPECT_EQ(grid.width, 2 * (6 + 1) + 1);
  EXPECT_EQ(grid.at(0, 0)[0], 9);
  EXPECT_EQ(grid.at(1, 1)[0], 255);      // first tile
  EXPECT_EQ(grid.at(4, 6)[0], 255);      // its scaled bottom-right
  EXPECT_EQ(grid.at(1, 8)[2], 255);      // second tile of row 0
  EXPECT_EQ(grid.at(6, 1)[2], 255);      // row 1
  EXPECT_EQ(grid.at(6, 8)[0], 9);        // row 1 has no second tile
}

TEST(Image, PngRoundTrip) {
  testing::TempDir dir;
  Image img(4, 5, {10, 20, 30});
  img.at(1, 2)[0] = 200;
  WritePng(dir.path() + "/a.png", img);
  const Image back = ReadImage(dir.path() + "/a.png");
  EXPECT_EQ(back.rgb, img.rgb);
}

TEST(Image, VideoIsWritten) {
  testing::TempDir dir;
  std::vector<Image> frames(4, Image(8, 8, {0, 128, 255}));
  WriteVideo(dir.path() + "/v.mp4", frames, 5.0, 4);
  std::FILE* f = std::fopen((dir.path() + "/v.mp4").c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::fseek(f, 0, SEEK_END);
  EXPECT_GT(std::ftell(f), 100);
  std::fclose(f);
}

TEST(Image, ReadMissingNamesPath) {
  try {
    ReadImage("/nonexistent/goal.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/goal.png: cannot read as an image (missing file or unknown format)");
  }
}

TEST(Image, MarkerUsesXYOrder) {
  Image img(8, 8);
  DrawMarker(img, 6.2, 1.4, {0, 255, 0}, 0);
  EXPECT_EQ(img.at(1, 6)[1], 255);  // row y=1, column x=6
  EXPECT_EQ(img.at(6, 1)[1], 0);
}

TEST(Image, ResizeAreaAverages) {
  Image img(2, 2);
  img.at(0, 0)[0] = 200;
  img.at(1, 1)[0] = 200;
  const Image small = ResizeArea(img, 1, 1);
  EXPECT_EQ(small.at(0, 0)[0], 100);
}

}  // namespace
}  // namespace vmpc::viz
