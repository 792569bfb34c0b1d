#include "vmpc/data_collection/recorder.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "vmpc/core/error.h"
#include "vmpc/core/random.h"

namespace vmpc::data_collection {
namespace {

void AppendFrame(const robot::Observation& obs, robot::Robot& robot, dataset::Trajectory& t,
                 std::vector<robot::Pose>* first_poses, EpisodeStats& stats) {
  const int H = robot.image_height(), W = robot.image_width();
  for (const auto& cam : obs.cameras) {
    VMPC_CHECK(cam.image.height == H && cam.image.width == W, "camera ", cam.name, " gave a ", cam.image.height, "×",
               cam.image.width, " image, expected ", H, "×", W);
    t.images.insert(t.images.end(), cam.image.rgb.begin(), cam.image.rgb.end());
  }
  for (double s : obs.state) t.states.push_back(static_cast<float>(s));
  t.gripper_closed.push_back(obs.gripper_closed ? 1 : 0);
  stats.grasp = stats.grasp || obs.grasping;
  if (auto* sim = robot.privileged()) {
    for (const auto& camera : sim->ObjectPixels())
      for (const auto& xy : camera) {
        t.obj_pixels.push_back(static_cast<float>(xy[0]));
        t.obj_pixels.push_back(static_cast<float>(xy[1]));
      }
    const auto poses = sim->ObjectPoses();
    if (first_poses->empty()) *first_poses = poses;
    for (size_t i = 0; i < poses.size(); ++i) {
      for (double p : poses[i].position) t.obj_poses.push_back(static_cast<float>(p));
      for (double q : poses[i].quaternion) t.obj_poses.push_back(static_cast<float>(q));
      const auto& a = (*first_poses)[i].position;
      const auto& b = poses[i].position;
      stats.max_object_displacement =
          std::max(stats.max_object_displacement, std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]));
    }
  }
}

}  // namespace

RecordedEpisode RecordEpisode(robot::Robot& robot, const robot::ExplorationOptions& explore, std::uint64_t seed,
                              std::int64_t index, bool reflex, const std::string& config_hash, int attempt) {
  VMPC_CHECK(attempt >= 0, "RecordEpisode: attempt must be >= 0, got ", attempt);
  const std::uint64_t episode_seed =
      attempt == 0 ? DeriveSeed(seed, {static_cast<std::uint64_t>(index)})
                   : DeriveSeed(seed, {static_cast<std::uint64_t>(index), static_cast<std::uint64_t>(attempt)});
  Rng rng(DeriveSeed(episode_seed, {1}));
  auto* sim = robot.privileged();
  const bool aimed = explore.aim_at_object > 0;
  VMPC_CHECK(!aimed || (sim && sim->num_objects() > 0), "explore.aim_at_object = ", explore.aim_at_object,
             " needs the simulator's object positions; robot '", robot.name(),
             "' has none: set explore.aim_at_object = 0");
  robot::ValidateExploration(explore);
  // unaimed: every macro-action drawn up front (the data sets' bytes); aimed: one at a time from where the gripper is
  const auto actions = aimed ? std::vector<robot::Action>{} : robot::SampleExploration(explore, rng);
  const size_t num_actions = static_cast<size_t>(explore.macro_actions) * static_cast<size_t>(explore.repeat);

  RecordedEpisode ep;
  dataset::Trajectory& t = ep.trajectory;
  dataset::TrajectoryMeta& m = t.meta;
  m.robot = robot.name();
  m.camera_names = robot.camera_names();
  m.image_height = robot.image_height();
  m.image_width = robot.image_width();
  const auto& ws = robot.workspace();
  for (int k = 0; k < 4; ++k) {
    m.action_low[k] = static_cast<float>(ws.action_low[k]);
    m.action_high[k] = static_cast<float>(ws.action_high[k]);
  }
  m.reflex = reflex;
  m.seed = seed;
  m.config_hash = config_hash;
  m.created_by = "vmpc collect 0.1.0";
  t.num_objects = sim ? sim->num_objects() : 0;

  std::vector<robot::Pose> first_poses;
  const robot::Observation first = robot.Reset(episode_seed);
  AppendFrame(first, robot, t, &first_poses, ep.stats);
  robot::State last = first.state;  // where the gripper is, for an aimed macro-action
  robot::Action a{};
  for (size_t i = 0; i < num_actions; ++i) {
    if (!aimed) {
      a = actions[i];
    } else if (i % static_cast<size_t>(explore.repeat) == 0) {
      if (rng.Bernoulli(explore.aim_at_object)) {
        const auto poses = sim->ObjectPoses();
        const auto& object = poses[static_cast<size_t>(rng.Int(0, static_cast<std::int64_t>(poses.size()) - 1))];
        const robot::AimPoints aim{{last[0], last[1], last[2]}, object.position};
        a = robot::SampleMacroAction(explore, rng, &aim);
      } else {
        a = robot::SampleMacroAction(explore, rng);
      }
    }
    const robot::StepResult r = robot.Step(a);
    if (r.status != robot::StepStatus::kOk) {
      ep.stats.status = r.status;
      ep.stats.detail = r.detail;
      return ep;
    }
    const robot::Action executed = ws.ClipAction(a);
    for (int k = 0; k < 4; ++k) t.actions.push_back(static_cast<float>(executed[k]));
    AppendFrame(r.observation, robot, t, &first_poses, ep.stats);
    last = r.observation.state;
  }
  t.num_frames = static_cast<int>(num_actions) + 1;
  return ep;
}

}  // namespace vmpc::data_collection
