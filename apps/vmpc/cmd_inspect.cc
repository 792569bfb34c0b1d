// vmpc inspect DIR: what a dataset holds, and a contact sheet of its frames.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>

#include "cli.h"
#include "commands.h"
#include "vmpc/core/error.h"
#include "vmpc/dataset/index.h"
#include "vmpc/viz/image.h"

namespace vmpc::app {
namespace {

struct InspectFlags {
  CommonFlags common;
  std::string dir;
  std::string sheet;
  int rows = 6;
  int every = 5;
  bool mark_objects = false;
  bool no_images = false;
};

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

std::string Fmt(const char* f, double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

void WriteSheet(const dataset::DatasetIndex& index, const InspectFlags& flags) {
  std::vector<std::vector<viz::Image>> rows;
  const int n = std::min<int>(flags.rows, static_cast<int>(index.trajectories.size()));
  for (int i = 0; i < n; ++i) {
    const dataset::Trajectory t = dataset::ReadTrajectory(index.trajectories[i].path);
    const auto d = t.dims();
    for (int c = 0; c < d.C; ++c) {
      std::vector<viz::Image> row;
      for (int f = 0; f < d.T; f += flags.every) {
        viz::Image img = viz::Image::FromRgb(d.H, d.W, &t.images[((static_cast<size_t>(f) * d.C + c) * d.H * d.W) * 3]);
        if (flags.mark_objects)
          for (int k = 0; k < d.N; ++k) {
            const float* p = &t.obj_pixels[((static_cast<size_t>(f) * d.C + c) * d.N + k) * 2];
            viz::DrawMarker(img, p[0], p[1], {255, 0, 255}, 1);
          }
        row.push_back(std::move(img));
      }
      rows.push_back(std::move(row));
    }
  }
  viz::TileOptions opts;
  opts.scale = 2;
  viz::WritePng(flags.sheet, viz::Tile(rows, opts));
}

int RunInspect(const InspectFlags& flags) {
  ConfigReader cfg = StartCommand(flags.common);
  cfg.CheckAllUsed();
  VMPC_CHECK(flags.rows >= 1 && flags.every >= 1, "--rows and --every must be >= 1");
  dataset::DatasetIndex index = dataset::IndexDataset(flags.dir);
  // every field of every file is read (a NaN, a short field, an image chunk that fails its checksum): a file that
  // fails is invalid, not summarised
  dataset::TrajectoryWindow w;
  std::vector<dataset::TrajectoryInfo> valid;
  for (auto& info : index.trajectories) {
    try {
      dataset::ReadWindow(info, 0, info.dims.T, w, /*with_images=*/!flags.no_images);
      valid.push_back(std::move(info));
    } catch (const Error& e) {
      index.invalid.emplace_back(info.path, e.what());
    }
  }
  index.trajectories = std::move(valid);
  std::cout << "dataset       " << flags.dir << "\n";
  std::cout << "trajectories  " << index.trajectories.size() << " valid, " << index.invalid.size() << " invalid, "
            << index.partial.size() << " partial (interrupted writes)\n";
  std::cout << "checked       " << (flags.no_images ? "every field of every file but the images (--no-images)"
                                                    : "every field of every file, each image chunk decoded")
            << "\n";
  for (const auto& [path, why] : index.invalid) std::cout << "  invalid: " << why << "\n";
  // one rule: exit 0 only for a data set whose every trajectory file is valid, and that has one
  const int status = index.trajectories.empty() || !index.invalid.empty() ? 1 : 0;
  if (index.trajectories.empty()) {
    std::cout << "(no valid trajectories)\n";
    return status;
  }
  const auto& first = index.trajectories.front();
  int tmin = std::numeric_limits<int>::max(), tmax = 0;
  long frames = 0, closed = 0;
  // objects in motion, in the first camera's pixels: object-steps that move more than kMovingPx, and steps with any
  long object_steps = 0, moving_object_steps = 0, steps = 0, moving_steps = 0;
  constexpr double kMovingPx = 0.5;
  Range actions[dataset::kActionDim], states[dataset::kStateDim];
  std::vector<std::string> robots;
  for (const auto& info : index.trajectories) {
    const int T = info.dims.T;
    tmin = std::min(tmin, T);
    tmax = std::max(tmax, T);
    frames += T;
    dataset::ReadWindow(info, 0, T, w, /*with_images=*/false);
    for (int t = 0; t + 1 < T; ++t)
      for (int k = 0; k < dataset::kActionDim; ++k) actions[k].Add(w.actions[t * dataset::kActionDim + k]);
    for (int t = 0; t < T; ++t) {
      for (int k = 0; k < dataset::kStateDim; ++k) states[k].Add(w.states[t * dataset::kStateDim + k]);
      closed += w.gripper_closed[t] != 0;
    }
    if (info.has_objects) {
      const int C = info.dims.C, N = info.dims.N;
      for (int t = 0; t + 1 < T; ++t) {
        bool any = false;
        for (int k = 0; k < N; ++k) {
          const float* a = &w.obj_pixels[((static_cast<size_t>(t) * C) * N + k) * 2];
          const float* b = &w.obj_pixels[((static_cast<size_t>(t + 1) * C) * N + k) * 2];
          const bool moving = std::hypot(b[0] - a[0], b[1] - a[1]) > kMovingPx;
          moving_object_steps += moving;
          any = any || moving;
        }
        object_steps += N;
        moving_steps += any;
        ++steps;
      }
    }
    if (std::find(robots.begin(), robots.end(), info.meta.robot) == robots.end()) robots.push_back(info.meta.robot);
  }
  std::cout << "steps         " << tmin - 1 << (tmin == tmax ? "" : "–" + std::to_string(tmax - 1))
            << " actions per trajectory, " << frames << " frames in all\n";
  std::cout << "cameras       " << first.dims.C << " (";
  for (size_t i = 0; i < first.meta.camera_names.size(); ++i) std::cout << (i ? ", " : "") << first.meta.camera_names[i];
  std::cout << ")\nimage size    " << first.dims.H << "×" << first.dims.W << " (H×W)\n";
  std::cout << "robot         ";
  for (size_t i = 0; i < robots.size(); ++i) std::cout << (i ? ", " : "") << robots[i];
  std::cout << "\nobjects       " << (first.has_objects ? std::to_string(first.dims.N) + " (obj_pixels, obj_poses)" : "none recorded")
            << "\nreflex        " << (first.meta.reflex ? "on" : "off") << "\n";
  char pct[32];
  std::snprintf(pct, sizeof(pct), "%.1f%%", 100.0 * closed / std::max(1L, frames));
  std::cout << "gripper closed " << pct << " of frames\n";
  if (object_steps > 0) {
    std::snprintf(pct, sizeof(pct), "%.1f%%", 100.0 * moving_object_steps / object_steps);
    std::cout << "object motion " << pct << " of object-steps move more than " << kMovingPx << " px ("
              << first.meta.camera_names.front() << " camera); "
              << Fmt("%.1f of %.0f steps per trajectory with an object moving\n",
                     static_cast<double>(moving_steps) / index.trajectories.size(),
                     static_cast<double>(steps) / index.trajectories.size());
  }
  const char* an[] = {"dx", "dy", "dz", "dyaw"};
  const char* sn[] = {"x", "y", "z", "yaw", "gripper"};
  std::cout << "action range ";
  for (int k = 0; k < dataset::kActionDim; ++k) std::cout << " " << an[k] << Fmt(" [%.3f, %.3f]", actions[k].lo, actions[k].hi);
  std::cout << "\nstate range  ";
  for (int k = 0; k < dataset::kStateDim; ++k) std::cout << " " << sn[k] << Fmt(" [%.3f, %.3f]", states[k].lo, states[k].hi);
  std::cout << "\n";
  if (!flags.sheet.empty()) {
    WriteSheet(index, flags);
    std::cout << "contact sheet " << flags.sheet << " (rows: trajectory × camera, columns: every " << flags.every
              << " frames)\n";
  }
  return status;
}

}  // namespace

Runner AddInspect(CLI::App& app) {
  auto flags = std::make_shared<InspectFlags>();
  CLI::App* cmd = app.add_subcommand("inspect", "summarise a dataset directory; --sheet writes a contact sheet. "
                                     "Exits 0 when every trajectory file is valid and there is at least one, else 1");
  AddCommonFlags(cmd, flags->common, "");
  cmd->add_option("dir", flags->dir, "dataset directory")->required();
  cmd->add_option("--sheet", flags->sheet, "write a contact sheet PNG here");
  cmd->add_option("--rows", flags->rows, "trajectories in the sheet")->capture_default_str();
  cmd->add_option("--every", flags->every, "frame step between sheet columns")->capture_default_str();
  cmd->add_flag("--mark-objects", flags->mark_objects, "mark obj_pixels in the sheet (magenta)");
  cmd->add_flag("--no-images", flags->no_images, "check every field but the images (faster on a large data set)");
  return [flags] { return RunInspect(*flags); };
}

}  // namespace vmpc::app
