#pragma once
/// Pictures for people: contact sheets, strips, annotated frames, as PNG.
/// OpenCV stays inside this library; callers see plain RGB buffers.
///
///   vmpc::viz::TileOptions opts;
///   opts.scale = 2;
///   vmpc::viz::Image sheet = vmpc::viz::Tile(rows, opts);
///   vmpc::viz::WritePng("sheet.png", sheet);
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vmpc/core/image.h"

namespace vmpc::viz {

/// The image type is core's (vmpc/core/image.h): the robot interface carries it
/// without this library.
using Image = vmpc::Image;

struct TileOptions {
  int scale = 1;  ///< nearest-neighbour upscaling of every tile
  int pad = 2;    ///< pixels between tiles
  std::array<std::uint8_t, 3> background = {255, 255, 255};
};

/// Lays rows of images out in a grid (rows may differ in length; tiles in a
/// column are left-aligned, each cell as big as the largest tile).
Image Tile(const std::vector<std::vector<Image>>& rows, const TileOptions& options = {});

/// Writes a PNG atomically.  @throws vmpc::Error naming the path on failure.
void WritePng(const std::string& path, const Image& image);
/// Reads a PNG/JPEG as RGB.  @throws vmpc::Error naming the path.
Image ReadImage(const std::string& path);

/// Draws a cross-hair marker centred at sub-pixel (x, y) (docs/design.md pixel order).
void DrawMarker(Image& image, double x, double y, std::array<std::uint8_t, 3> rgb, int size = 3);
/// Writes a short label in the top-left corner.
void DrawLabel(Image& image, const std::string& text, std::array<std::uint8_t, 3> rgb = {255, 255, 255});
/// Writes frames (all of one size) as an MP4 video (OpenCV, mp4v), atomically.
void WriteVideo(const std::string& path, const std::vector<Image>& frames, double fps = 5.0, int scale = 2);
/// Area resize (what the dataset uses to go from native to 48×64).
Image ResizeArea(const Image& image, int height, int width);

}  // namespace vmpc::viz
