#include "vmpc/core/image.h"

#include <algorithm>

#include "vmpc/core/error.h"

namespace vmpc {

Image::Image(int h, int w, std::array<std::uint8_t, 3> fill) : height(h), width(w) {
  VMPC_CHECK(h >= 0 && w >= 0, "image size must be >= 0, got ", h, "×", w);
  rgb.resize(static_cast<std::size_t>(h) * w * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) std::copy(fill.begin(), fill.end(), rgb.begin() + i);
}

Image Image::FromRgb(int h, int w, const std::uint8_t* data) {
  Image img;
  img.height = h;
  img.width = w;
  img.rgb.assign(data, data + static_cast<std::size_t>(h) * w * 3);
  return img;
}

}  // namespace vmpc
