#include "vmpc/task/task.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "vmpc/config/config_reader.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/random.h"

namespace vmpc::task {
namespace fs = std::filesystem;

double SimTaskInfo::distance() const {
  return std::hypot(goal_pose.position[0] - start_pose.position[0], goal_pose.position[1] - start_pose.position[1]);
}

bool Task::has_start() const {
  for (const auto& c : cameras)
    if (c.start_points.empty()) return false;
  return !cameras.empty();
}

namespace {

std::vector<Point> ReadPoints(ConfigReader& cfg, const std::string& key, const std::string& path) {
  std::vector<Point> out;
  for (const auto& p : cfg.Require<std::vector<std::vector<double>>>(key)) {
    VMPC_CHECK(p.size() == 2, path, ": ", key, ": each point must be [x, y] (pixels at the stored size), got ",
               p.size(), " numbers");
    out.push_back({p[0], p[1]});
  }
  return out;
}

viz::Image ReadTaskImage(const std::string& task_path, const std::string& key, const std::string& file) {
  const fs::path p = fs::path(task_path).parent_path() / file;
  VMPC_CHECK(fs::exists(p), task_path, ": ", key, " = \"", file, "\": no such image (", p.string(),
             "); paths are relative to the task file");
  try {
    return viz::ReadImage(p.string());
  } catch (const Error& e) {
    Fail(task_path, ": ", key, " = \"", file, "\": ", e.what());
  }
}

std::string PointsToml(const std::vector<Point>& pts) {
  std::ostringstream os;
  os.precision(10);
  os << "[";
  for (size_t i = 0; i < pts.size(); ++i) os << (i ? ", " : "") << "[" << pts[i][0] << ", " << pts[i][1] << "]";
  os << "]";
  return os.str();
}

template <size_t N>
std::string ArrayToml(const std::array<double, N>& a) {
  std::ostringstream os;
  os.precision(10);
  os << "[";
  for (size_t i = 0; i < N; ++i) os << (i ? ", " : "") << a[i];
  os << "]";
  return os.str();
}

template <size_t N>
std::array<double, N> ReadArray(ConfigReader& cfg, const std::string& key, const std::string& path) {
  const auto v = cfg.Require<std::vector<double>>(key);
  VMPC_CHECK(v.size() == N, path, ": ", key, " must have ", N, " numbers, got ", v.size());
  std::array<double, N> a{};
  for (size_t i = 0; i < N; ++i) a[i] = v[i];
  return a;
}

}  // namespace

Task ReadTask(const std::string& path) {
  VMPC_CHECK(fs::exists(path), "task file ", path, " does not exist; write one with `vmpc make-task`");
  ConfigReader cfg = ConfigReader::FromFile(path);
  Task t;
  const auto names = cfg.Require<std::vector<std::string>>("cameras");
  VMPC_CHECK(!names.empty(), path, ": cameras is empty; list the cameras the task uses");
  for (const auto& name : names) {
    const std::string k = "camera." + name + ".";
    VMPC_CHECK(cfg.Has(k + "goal_image"), path, ": camera '", name, "' has no goal_image (expected [camera.", name,
               "] with goal_image and goal_points)");
    CameraTask c;
    c.name = name;
    c.goal_image = ReadTaskImage(path, k + "goal_image", cfg.Require<std::string>(k + "goal_image"));
    c.goal_points = ReadPoints(cfg, k + "goal_points", path);
    if (cfg.Has(k + "start_image"))
      c.start_image = ReadTaskImage(path, k + "start_image", cfg.Require<std::string>(k + "start_image"));
    if (cfg.Has(k + "start_points")) c.start_points = ReadPoints(cfg, k + "start_points", path);
    t.cameras.push_back(std::move(c));
  }
  if (cfg.Has("sim.seed")) {
    t.sim.present = true;
    // the scene's 64-bit seed, written as TOML's signed integer (two's complement)
    t.sim.seed = static_cast<std::uint64_t>(cfg.Require<std::int64_t>("sim.seed"));
    t.sim.task_set = cfg.Get<std::string>("sim.task_set", "");
    const std::int64_t object = cfg.Require<std::int64_t>("sim.object");
    VMPC_CHECK(object >= 0 && object < 1000, path, ": sim.object must be an object's index (>= 0), got ", object);
    t.sim.object = static_cast<int>(object);
    t.sim.start_pose.position = ReadArray<3>(cfg, "sim.start_position", path);
    t.sim.goal_pose.position = ReadArray<3>(cfg, "sim.goal_position", path);
    t.sim.goal_pose.quaternion = ReadArray<4>(cfg, "sim.goal_quaternion", path);
    t.sim.start_pose.quaternion = ReadArray<4>(cfg, "sim.start_quaternion", path);
  }
  cfg.CheckAllUsed();
  ValidateTask(t, path);
  return t;
}

void ValidateTask(const Task& t, const std::string& source) {
  VMPC_CHECK(!t.cameras.empty(), source, ": the task has no cameras");
  const int H = t.cameras[0].goal_image.height, W = t.cameras[0].goal_image.width;
  const size_t n = t.cameras[0].goal_points.size();
  VMPC_CHECK(n > 0, source, ": camera '", t.cameras[0].name, "' has no goal_points; give at least one [x, y]");
  for (const auto& c : t.cameras) {
    VMPC_CHECK(c.goal_image.height == H && c.goal_image.width == W, source, ": camera '", c.name, "': goal image is ",
               c.goal_image.height, "x", c.goal_image.width, " but camera '", t.cameras[0].name, "' has ", H, "x", W);
    VMPC_CHECK(c.goal_points.size() == n, source, ": camera '", c.name, "' has ", c.goal_points.size(),
               " goal_points but camera '", t.cameras[0].name, "' has ", n, "; every camera designates the same points");
    VMPC_CHECK(c.start_points.empty() || c.start_points.size() == n, source, ": camera '", c.name, "' has ",
               c.start_points.size(), " start_points but ", n, " goal_points");
    if (!c.start_image.rgb.empty())
      VMPC_CHECK(c.start_image.height == H && c.start_image.width == W, source, ": camera '", c.name,
                 "': start image is ", c.start_image.height, "x", c.start_image.width, ", goal image ", H, "x", W);
    auto check = [&](const std::vector<Point>& pts, const char* field) {
      for (const auto& p : pts)
        VMPC_CHECK(p[0] >= 0 && p[0] <= W - 1 && p[1] >= 0 && p[1] <= H - 1, source, ": camera '", c.name, "' ",
                   field, " [", p[0], ", ", p[1], "] is outside the ", W, "x", H,
                   " image (x in [0, ", W - 1, "], y in [0, ", H - 1, "])");
    };
    check(c.goal_points, "goal_points");
    check(c.start_points, "start_points");
  }
  if (t.sim.present) {
    auto finite = [&](const auto& v, const char* field) {
      for (const double x : v)
        VMPC_CHECK(std::isfinite(x), source, ": sim.", field, " holds ", x, "; every value must be finite");
    };
    finite(t.sim.start_pose.position, "start_position");
    finite(t.sim.start_pose.quaternion, "start_quaternion");
    finite(t.sim.goal_pose.position, "goal_position");
    finite(t.sim.goal_pose.quaternion, "goal_quaternion");
    auto unit = [&](const auto& q, const char* field) {
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      VMPC_CHECK(std::abs(n - 1) < 1e-3, source, ": sim.", field, " has norm ", n, "; a rotation is a unit "
                 "quaternion [w, x, y, z]");
    };
    unit(t.sim.start_pose.quaternion, "start_quaternion");
    unit(t.sim.goal_pose.quaternion, "goal_quaternion");
  }
}

void WriteTask(const std::string& path, const Task& t) {
  const fs::path p(path);
  VMPC_CHECK(!path.empty() && p.has_filename() && !fs::is_directory(p), "--out '", path,
             "': name the task file to write (e.g. tasks/t1.toml; its images go beside it), not ",
             path.empty() ? "an empty path" : "a directory");
  ValidateTask(t, path);
  if (!p.parent_path().empty()) MakeDirs(p.parent_path().string());
  const std::string stem = p.stem().string();
  std::ostringstream os;
  os << "# a vmpc task (docs/design.md section 8); image paths are relative to this file\ncameras = [";
  for (size_t i = 0; i < t.cameras.size(); ++i) os << (i ? ", " : "") << '"' << t.cameras[i].name << '"';
  os << "]\n";
  for (const auto& c : t.cameras) {
    const std::string goal = stem + "_goal_" + c.name + ".png";
    viz::WritePng((p.parent_path() / goal).string(), c.goal_image);
    os << "\n[camera." << c.name << "]\ngoal_image = \"" << goal << "\"\ngoal_points = " << PointsToml(c.goal_points)
       << "\n";
    if (!c.start_image.rgb.empty()) {
      const std::string start = stem + "_start_" + c.name + ".png";
      viz::WritePng((p.parent_path() / start).string(), c.start_image);
      os << "start_image = \"" << start << "\"\n";
    }
    if (!c.start_points.empty()) os << "start_points = " << PointsToml(c.start_points) << "\n";
  }
  if (t.sim.present) {
    os << "\n[sim]\nseed = " << static_cast<std::int64_t>(t.sim.seed) << "\ntask_set = \"" << t.sim.task_set
       << "\"\nobject = " << t.sim.object << "\nstart_position = " << ArrayToml(t.sim.start_pose.position)
       << "\nstart_quaternion = " << ArrayToml(t.sim.start_pose.quaternion)
       << "\ngoal_position = " << ArrayToml(t.sim.goal_pose.position)
       << "\ngoal_quaternion = " << ArrayToml(t.sim.goal_pose.quaternion) << "\n# start-to-goal distance "
       << t.sim.distance() * 100 << " cm\n";
  }
  WriteTextFile(path, os.str());
}

void CheckTaskMatchesRobot(const Task& t, const std::vector<std::string>& cameras, int height, int width,
                           const std::string& source) {
  std::vector<std::string> names;
  for (const auto& c : t.cameras) names.push_back(c.name);
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  VMPC_CHECK(names == cameras, source, ": the task's cameras [", join(names), "] are not the robot's [",
             join(cameras), "] (", names.size(), " vs ", cameras.size(), "); make the task with this robot");
  VMPC_CHECK(t.cameras[0].goal_image.height == height && t.cameras[0].goal_image.width == width, source,
             ": the task's images are ", t.cameras[0].goal_image.height, "x", t.cameras[0].goal_image.width,
             " but the robot stores ", height, "x", width);
}

TaskSetOptions TaskSetByName(const std::string& name, double success_px) {
  VMPC_CHECK(std::isfinite(success_px) && success_px > 0, "the success threshold must be > 0 px, got ", success_px);
  if (name == "long") return {"long", 0.25, 0.35, 0.04, kStartBeyondSuccess * success_px};
  if (name == "short") return {"short", 0.12, 0.18, 0.04, kStartBeyondSuccess * success_px};
  Fail("task set '", name, "' does not exist; valid task sets are: long, short");
}

Task GenerateSimTask(robot::Robot& robot, std::uint64_t seed, const TaskSetOptions& set) {
  robot::SimPrivileged* sim = robot.privileged();
  VMPC_CHECK(sim != nullptr, "generating a task from a seed needs the simulation (--robot sim); robot '",
             robot.name(), "' has no privileged scene access; use `vmpc make-task` with goal images instead");
  VMPC_CHECK(set.distance_min > 0 && set.distance_max >= set.distance_min, "task set '", set.name,
             "': distances must satisfy 0 < min <= max, got ", set.distance_min, ", ", set.distance_max);
  const robot::Workspace& ws = robot.workspace();
  Rng rng(DeriveSeed(seed, {0x7a5c}));
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::uint64_t scene_seed = DeriveSeed(seed, {static_cast<std::uint64_t>(attempt)});
    const robot::Observation at_start = robot.Reset(scene_seed);
    const auto poses = sim->ObjectPoses();
    const auto start_px = sim->ObjectPixels();
    for (int draw = 0; draw < 50; ++draw) {
      const int obj = static_cast<int>(rng.Int(0, sim->num_objects() - 1));
      const double d = rng.Uniform(set.distance_min, set.distance_max), th = rng.Uniform(-M_PI, M_PI);
      robot::Pose goal = poses[obj];
      goal.position[0] += d * std::cos(th);
      goal.position[1] += d * std::sin(th);
      bool ok = true;
      for (int k = 0; k < 2; ++k)
        ok = ok && goal.position[k] >= ws.low[k] + set.margin && goal.position[k] <= ws.high[k] - set.margin;
      for (int o = 0; o < sim->num_objects() && ok; ++o)
        if (o != obj)
          ok = std::hypot(goal.position[0] - poses[o].position[0], goal.position[1] - poses[o].position[1]) > 0.1;
      if (!ok) continue;
      Task t;
      t.sim.present = true;
      t.sim.seed = scene_seed;
      t.sim.task_set = set.name;
      t.sim.object = obj;
      t.sim.start_pose = poses[obj];
      t.sim.goal_pose = goal;
      const robot::Observation at_goal = sim->PlaceObject(obj, goal);
      const auto goal_px = sim->ObjectPixels();
      sim->PlaceObject(obj, poses[obj]);
      const int H = robot.image_height(), W = robot.image_width();
      bool visible = true;
      for (size_t c = 0; c < at_goal.cameras.size(); ++c)
        for (const auto* px : {&goal_px[c][obj], &start_px[c][obj]})
          visible = visible && (*px)[0] >= 0 && (*px)[0] <= W - 1 && (*px)[1] >= 0 && (*px)[1] <= H - 1;
      if (!visible) continue;
      // success must mean the push was done: the start well beyond the threshold in the deciding camera
      if (std::hypot(goal_px[0][obj][0] - start_px[0][obj][0], goal_px[0][obj][1] - start_px[0][obj][1]) <
          set.min_start_px)
        continue;
      for (size_t c = 0; c < at_goal.cameras.size(); ++c) {
        CameraTask ct;
        ct.name = at_goal.cameras[c].name;
        ct.goal_image = at_goal.cameras[c].image;
        ct.goal_points = {goal_px[c][obj]};
        ct.start_image = at_start.cameras[c].image;
        ct.start_points = {start_px[c][obj]};
        t.cameras.push_back(std::move(ct));
      }
      return t;
    }
  }
  Fail("task set '", set.name, "': no goal ", set.distance_min * 100, "-", set.distance_max * 100,
       " cm from an object fits inside the workspace, in sight and at least ", set.min_start_px,
       " px from the start in the first camera, in 100 scenes (seed ", seed,
       "); use a larger workspace, other distances or a smaller success threshold");
}

robot::Observation ResetToTask(robot::Robot& robot, const Task& t) {
  VMPC_CHECK(t.sim.present, "the task has no [sim] section (scene seed, object, poses): it is a real-robot task; "
                            "in simulation use --task-seed or a task made with `vmpc make-task --robot sim`");
  robot::SimPrivileged* sim = robot.privileged();
  VMPC_CHECK(sim != nullptr, "a simulated task needs --robot sim");
  VMPC_CHECK(t.sim.object >= 0 && t.sim.object < sim->num_objects(), "the task moves object ", t.sim.object,
             " but the scene has ", sim->num_objects(), " objects");
  robot::Observation obs = robot.Reset(t.sim.seed);
  const auto pose = sim->ObjectPoses()[t.sim.object];
  const double err = std::hypot(pose.position[0] - t.sim.start_pose.position[0],
                                pose.position[1] - t.sim.start_pose.position[1]);
  VMPC_CHECK(err < 2e-3, "the scene of seed ", t.sim.seed, " puts object ", t.sim.object, " ", err * 100,
             " cm from where the task says; the task was made with other sim settings (use the same [sim] config "
             "as `vmpc make-task`)");
  return obs;
}

}  // namespace vmpc::task
