// vmpc preview: the cameras as the models will see them (48×64), for setting
// them up; a window where there is a display, PNGs otherwise.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "commands.h"
#include "deploy_config.h"
#include "points.h"
#include "robot_config.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/viz/image.h"

namespace vmpc::app {
namespace {

struct PreviewFlags {
  CommonFlags common;
  std::string out;
  int frames = 1;
  int scale = 6;
};

/// The stored-size images, enlarged, side by side; the native frames under them.
viz::Image Sheet(const robot::Observation& obs, int scale) {
  std::vector<viz::Image> stored, native;
  for (const auto& c : obs.cameras) {
    viz::TileOptions big;
    big.scale = scale;
    stored.push_back(viz::Tile({{c.image}}, big));
    native.push_back(c.native);
  }
  viz::TileOptions t;
  t.pad = 4;
  return viz::Tile({stored, native}, t);
}

int RunPreview(const PreviewFlags& f) {
  ConfigReader cfg = StartCommand(f.common);
  const RobotSetup setup = ReadRobot(cfg, "deploy.robot", StopFlag());
  ReadRunnerOptions(cfg);  // one deploy config serves deploy, make-task and preview
  cfg.CheckAllUsed();
  VMPC_CHECK(f.frames >= 1, "--frames must be >= 1, got ", f.frames);
  VMPC_CHECK(f.scale >= 1 && f.scale <= 16, "--scale must be in [1, 16], got ", f.scale);
  VMPC_CHECK(!f.out.empty() || HaveDisplay(), "no display for the preview window: pass --out DIR to write PNGs instead");
  auto robot = setup.make();
  if (!f.out.empty()) MakeDirs(f.out);
  const std::string title = "vmpc preview: " + robot->name() + " (Esc closes)";
  for (int i = 0; !f.out.empty() ? i < f.frames : true; ++i) {
    if (StopFlag()->load()) break;
    const robot::Observation obs = robot->Observe();
    const viz::Image sheet = Sheet(obs, f.scale);
    if (!f.out.empty()) {
      char name[32];
      std::snprintf(name, sizeof(name), "/preview_%03d.png", i);
      viz::WritePng(f.out + name, sheet);
      for (const auto& c : obs.cameras)
        std::printf("preview %d: camera %s %dx%d native -> %dx%d, stamp %.3f s\n", i, c.name.c_str(), c.native.width,
                    c.native.height, c.image.width, c.image.height, c.stamp);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    cv::Mat rgb(sheet.height, sheet.width, CV_8UC3, const_cast<std::uint8_t*>(sheet.rgb.data())), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imshow(title, bgr);
    if (cv::waitKey(50) == 27) break;
  }
  if (!f.out.empty()) std::cout << "preview: " << f.frames << " sheets in " << f.out << "\n";
  return 0;
}

}  // namespace

Runner AddPreview(CLI::App& app) {
  auto f = std::make_shared<PreviewFlags>();
  CLI::App* cmd = app.add_subcommand("preview", "show the cameras as the models see them (48x64), for setting them up");
  AddCommonFlags(cmd, f->common, "configs/deploy/sim.toml");
  AddKeyFlag<std::string>(cmd, f->common, "--robot", "deploy.robot", "sim (default) or sawyer");
  cmd->add_option("--out", f->out, "write PNG sheets here instead of opening a window");
  cmd->add_option("--frames", f->frames, "sheets to write with --out")->capture_default_str();
  cmd->add_option("--scale", f->scale, "enlargement of the stored-size images")->capture_default_str();
  return [f] { return RunPreview(*f); };
}

}  // namespace vmpc::app
