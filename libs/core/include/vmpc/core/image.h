#pragma once
/// An 8-bit RGB image, row-major H×W×3: what a camera gives and the robot
/// interface carries.  Pictures made of it (grids, PNG, MP4, markers) are
/// vmpc/viz/image.h's, where it is also viz::Image.
///
///   vmpc::Image img(48, 64, {255, 0, 0});
///   img.at(y, x)[1] = 128;
#include <array>
#include <cstdint>
#include <vector>

namespace vmpc {

/// The stored image size of the data, the models and the robots wherever a
/// config does not say otherwise (docs/design.md section 3: the paper's 48×64).
inline constexpr int kStoredImageHeight = 48;
inline constexpr int kStoredImageWidth = 64;

struct Image {
  int height = 0;
  int width = 0;
  std::vector<std::uint8_t> rgb;

  Image() = default;
  /// @throws vmpc::Error on a negative size.
  Image(int h, int w, std::array<std::uint8_t, 3> fill = {0, 0, 0});
  /// Copies an H×W×3 buffer.
  static Image FromRgb(int h, int w, const std::uint8_t* data);
  std::uint8_t* at(int y, int x) { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
  const std::uint8_t* at(int y, int x) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

}  // namespace vmpc
