#include "vmpc/viz/image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"

namespace vmpc::viz {
namespace {

cv::Mat AsMat(Image& image) { return cv::Mat(image.height, image.width, CV_8UC3, image.rgb.data()); }

}  // namespace

Image Tile(const std::vector<std::vector<Image>>& rows, const TileOptions& o) {
  VMPC_CHECK(o.scale >= 1 && o.pad >= 0, "Tile: scale must be >= 1 and pad >= 0");
  int cell_h = 0, cell_w = 0;
  std::size_t cols = 0;
  for (const auto& row : rows) {
    cols = std::max(cols, row.size());
    for (const auto& img : row) {
      cell_h = std::max(cell_h, img.height * o.scale);
      cell_w = std::max(cell_w, img.width * o.scale);
    }
  }
  const int H = static_cast<int>(rows.size()) * (cell_h + o.pad) + o.pad;
  const int W = static_cast<int>(cols) * (cell_w + o.pad) + o.pad;
  Image out(H, W, o.background);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      const Image& img = rows[r][c];
      const int y0 = o.pad + static_cast<int>(r) * (cell_h + o.pad), x0 = o.pad + static_cast<int>(c) * (cell_w + o.pad);
      for (int y = 0; y < img.height * o.scale; ++y)
        for (int x = 0; x < img.width * o.scale; ++x)
          std::copy_n(img.at(y / o.scale, x / o.scale), 3, out.at(y0 + y, x0 + x));
    }
  return out;
}

void WritePng(const std::string& path, const Image& image) {
  VMPC_CHECK(image.height > 0 && image.width > 0, path, ": cannot write an empty image");
  Image copy = image;
  cv::Mat bgr;
  cv::cvtColor(AsMat(copy), bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> bytes;
  VMPC_CHECK(cv::imencode(".png", bgr, bytes), path, ": PNG encoding failed");
  WriteTextFile(path, std::string(bytes.begin(), bytes.end()));
}

Image ReadImage(const std::string& path) {
  std::error_code ec;
  // a FIFO would block the read for ever: only regular files are images
  VMPC_CHECK(!std::filesystem::exists(path, ec) || std::filesystem::is_regular_file(path, ec), path,
             ": not a regular file (a directory, FIFO or device); an image is a PNG or JPEG file");
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  VMPC_CHECK(!bgr.empty(), path, ": cannot read as an image (missing file or unknown format)");
  Image img(bgr.rows, bgr.cols);
  cv::Mat rgb = AsMat(img);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return img;
}

void DrawMarker(Image& image, double x, double y, std::array<std::uint8_t, 3> rgb, int size) {
  const int cx = static_cast<int>(std::lround(x)), cy = static_cast<int>(std::lround(y));
  for (int d = -size; d <= size; ++d) {
    for (auto [px, py] : {std::pair{cx + d, cy}, std::pair{cx, cy + d}}) {
      if (px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
      std::copy(rgb.begin(), rgb.end(), image.at(py, px));
    }
  }
}

void DrawLabel(Image& image, const std::string& text, std::array<std::uint8_t, 3> rgb) {
  cv::Mat m = AsMat(image);
  const double scale = std::max(0.25, image.height / 160.0);
  cv::putText(m, text, {2, std::max(8, static_cast<int>(12 * scale * 2))}, cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(rgb[0], rgb[1], rgb[2]), 1, cv::LINE_AA);
}

void WriteVideo(const std::string& path, const std::vector<Image>& frames, double fps, int scale) {
  VMPC_CHECK(!frames.empty(), path, ": no frames to write");
  VMPC_CHECK(scale >= 1, "WriteVideo: scale must be >= 1");
  const int H = frames[0].height, W = frames[0].width;
  AtomicFile out(path);
  // OpenCV picks the container from the extension: keep it on the temporary
  const std::string temp = out.temp_path() + ".mp4";
  {
    cv::VideoWriter writer(temp, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(W * scale, H * scale));
    VMPC_CHECK(writer.isOpened(), path, ": cannot open a video writer (OpenCV built without FFmpeg?)");
    for (const Image& f : frames) {
      VMPC_CHECK(f.height == H && f.width == W, path, ": all frames must be ", H, "×", W);
      Image copy = f;
      cv::Mat bgr, big;
      cv::cvtColor(AsMat(copy), bgr, cv::COLOR_RGB2BGR);
      cv::resize(bgr, big, cv::Size(W * scale, H * scale), 0, 0, cv::INTER_NEAREST);
      writer.write(big);
    }
  }
  std::rename(temp.c_str(), out.temp_path().c_str());
  out.Commit();
}

Image ResizeArea(const Image& image, int height, int width) {
  Image copy = image;
  Image out(height, width);
  cv::Mat dst = AsMat(out);
  cv::resize(AsMat(copy), dst, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace vmpc::viz
