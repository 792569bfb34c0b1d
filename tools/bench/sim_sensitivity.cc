// How much of a push's outcome a camera cannot see: the simulated pushing
// scene of configs/collect/sim_push.toml (its physics, objects, start
// distribution and random exploration), and at every real step the same step
// again from copies of the state in which what a 48x64 camera resolves only
// to about a pixel is changed a little: the arm (and its target) moved by a
// few millimetres, every object moved or turned, or all of it (1 px is ~1 cm
// at the workspace's centre).  For the objects the real step moved more
// than 1 px, the table gives the error of predicting their motion by the
// twin's motion, against predicting no motion (the stay-put baseline of the
// trainer's obj_dist ratios, docs/design.md section 4).  An offset of 0 must
// give 0 (the physics is deterministic).  Not a speed benchmark: an experiment
// that prints a table (docs/experiments.md).
//
//   build/bin/sim_sensitivity [--config configs/collect/sim_push.toml] [--episodes 100] [--seed 0]
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "vmpc/config/config_reader.h"
#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/core/random.h"
#include "vmpc/robot/exploration.h"
#include "vmpc/runtime/runtime.h"
#include "vmpc/sim/sim_robot.h"

using namespace vmpc;

namespace {

// One twin: the arm moved by arm_mm, every object by object_mm and turned by
// yaw_deg, each in its own random direction.
struct Perturbation {
  double arm_mm = 0, object_mm = 0, yaw_deg = 0;
};

struct Sums {
  double error = 0, stay_put = 0;
  long moved = 0, over_1px = 0;
};

// The objects' pixels in the first camera for the state `d`.
std::vector<std::array<double, 2>> Pixels(const mjModel* m, const mjData* d, const std::vector<int>& bodies, int cam,
                                          int H, int W) {
  std::vector<std::array<double, 2>> out;
  for (int b : bodies) {
    std::array<double, 2> xy{};
    sim::ProjectPoint(&d->xpos[3 * b], &d->cam_xpos[3 * cam], &d->cam_xmat[9 * cam], m->cam_fovy[cam], H, W,
                      xy.data());
    out.push_back(xy);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config = "configs/collect/sim_push.toml";
  int episodes = 100;
  std::uint64_t seed = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--config")) config = argv[i + 1];
    else if (!std::strcmp(argv[i], "--episodes")) episodes = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seed")) seed = std::strtoull(argv[i + 1], nullptr, 10);
    else {
      std::fprintf(stderr, "sim_sensitivity: unknown flag %s (--config FILE, --episodes N, --seed S)\n", argv[i]);
      return 1;
    }
  }
  ProcessOptions process;
  process.log_level = "warn";
  process.num_threads = 1;
  SetUpProcess(process);
  try {
    auto cfg = ConfigReader::FromFile(config);
    sim::SimRobotOptions o;
    ReadFields(cfg, o);
    robot::ExplorationOptions explore;
    ReadFields(cfg, explore);
    o.scene.cameras.resize(1);  // the first camera (front): the shipped models' only one
    o.render = false;
    auto robot = sim::MakeSimRobot(o);
    const sim::SimWorld* world = sim::AsSimWorld(*robot);
    const mjModel* m = world->mj_model();
    const int cam = world->camera_ids()[0], H = robot->image_height(), W = robot->image_width();
    std::vector<int> bodies;
    for (int i = 0; i < o.scene.objects.count; ++i)
      bodies.push_back(mj_name2id(m, mjOBJ_BODY, ("obj" + std::to_string(i)).c_str()));
    const int qx = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "slide_x")];
    const int qy = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "slide_y")];
    std::vector<int> object_qpos;
    for (int i = 0; i < o.scene.objects.count; ++i)
      object_qpos.push_back(m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, ("obj" + std::to_string(i)).c_str())]);

    const std::vector<Perturbation> twins = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {5, 0, 0}, {10, 0, 0},
                                             {0, 2, 0}, {0, 5, 0}, {0, 0, 2}, {0, 0, 5}, {0, 0, 10},
                                             {0, 0, 20}, {0, 0, 45}, {5, 5, 3},  {5, 5, 15}, {5, 5, 30}};
    std::vector<Sums> sums(twins.size());
    mjData* twin = mj_makeData(m);
    mjData* fresh = mj_makeData(m);
    Rng direction(DeriveSeed(seed, {0xd1}));
    for (int e = 0; e < episodes; ++e) {
      const std::uint64_t episode_seed = DeriveSeed(seed, {static_cast<std::uint64_t>(e)});
      Rng rng(DeriveSeed(episode_seed, {1}));
      const auto actions = robot::SampleExploration(explore, rng);
      robot->Reset(episode_seed);
      for (const robot::Action& a : actions) {
        // positions from mj_forward (MuJoCo's xpos after a step lag its qpos by one sub-step)
        const mjData* live = world->mj_data();
        mj_copyData(fresh, m, live);
        mj_forward(m, fresh);
        const auto before = Pixels(m, fresh, bodies, cam, H, W);
        std::vector<std::vector<std::array<double, 2>>> shifted;
        for (const Perturbation& twin_of : twins) {
          mj_copyData(twin, m, live);
          sim::SimWorld::Control c = world->control();
          const double angle = direction.Uniform(0, 2 * M_PI);
          const double dx = 1e-3 * twin_of.arm_mm * std::cos(angle), dy = 1e-3 * twin_of.arm_mm * std::sin(angle);
          twin->qpos[qx] += dx;
          twin->qpos[qy] += dy;
          c.target[0] += dx;
          c.target[1] += dy;
          for (int q : object_qpos) {
            const double a = direction.Uniform(0, 2 * M_PI);
            twin->qpos[q] += 1e-3 * twin_of.object_mm * std::cos(a);
            twin->qpos[q + 1] += 1e-3 * twin_of.object_mm * std::sin(a);
            // turned about the world's z: q' = (cos h, 0, 0, sin h) * q, h half the angle
            const double h = 0.5 * (direction.Bernoulli(0.5) ? 1 : -1) * twin_of.yaw_deg * M_PI / 180;
            const double w = twin->qpos[q + 3], x = twin->qpos[q + 4], y = twin->qpos[q + 5], z = twin->qpos[q + 6];
            const double cw = std::cos(h), sz = std::sin(h);
            twin->qpos[q + 3] = cw * w - sz * z;
            twin->qpos[q + 4] = cw * x - sz * y;
            twin->qpos[q + 5] = cw * y + sz * x;
            twin->qpos[q + 6] = cw * z + sz * w;
          }
          mj_forward(m, twin);
          const auto twin_before = Pixels(m, twin, bodies, cam, H, W);
          world->StepPhysics(twin, c, a);
          mj_forward(m, twin);
          auto motion = Pixels(m, twin, bodies, cam, H, W);  // the twin's motion of each object
          for (size_t k = 0; k < motion.size(); ++k)
            for (int j = 0; j < 2; ++j) motion[k][j] -= twin_before[k][j];
          shifted.push_back(motion);
        }
        if (robot->Step(a).status != robot::StepStatus::kOk) break;
        mj_copyData(fresh, m, world->mj_data());
        mj_forward(m, fresh);
        const auto after = Pixels(m, fresh, bodies, cam, H, W);
        for (size_t k = 0; k < bodies.size(); ++k) {
          const double mx = after[k][0] - before[k][0], my = after[k][1] - before[k][1];
          const double motion = std::hypot(mx, my);
          if (motion <= 1.0) continue;
          for (size_t i = 0; i < twins.size(); ++i) {
            const double err = std::hypot(mx - shifted[i][k][0], my - shifted[i][k][1]);
            sums[i].error += err;
            sums[i].stay_put += motion;
            sums[i].moved += 1;
            sums[i].over_1px += err > 1.0;
          }
        }
      }
    }
    mj_deleteData(twin);
    mj_deleteData(fresh);
    // the image's scale at the workspace's centre
    const auto& ws = o.scene.workspace;
    const double c0[3] = {(ws.low[0] + ws.high[0]) / 2, (ws.low[1] + ws.high[1]) / 2, 0.02};
    const double c1[3] = {c0[0] + 0.01, c0[1], c0[2]}, c2[3] = {c0[0], c0[1] + 0.01, c0[2]};
    const mjData* d = world->mj_data();
    double p0[2], p1[2], p2[2];
    sim::ProjectPoint(c0, &d->cam_xpos[3 * cam], &d->cam_xmat[9 * cam], m->cam_fovy[cam], H, W, p0);
    sim::ProjectPoint(c1, &d->cam_xpos[3 * cam], &d->cam_xmat[9 * cam], m->cam_fovy[cam], H, W, p1);
    sim::ProjectPoint(c2, &d->cam_xpos[3 * cam], &d->cam_xmat[9 * cam], m->cam_fovy[cam], H, W, p2);
    std::printf("%s, %d episodes of random exploration (seed %llu), %dx%d, 1 cm at the workspace's centre = %.2f px "
                "(x) / %.2f px (y)\n\n", config.c_str(), episodes, static_cast<unsigned long long>(seed), H, W,
                std::hypot(p1[0] - p0[0], p1[1] - p0[1]), std::hypot(p2[0] - p0[0], p2[1] - p0[1]));
    std::printf("| arm moved | objects moved | objects turned | objects moved > 1 px | mean motion (px) | twin's "
                "error (px) | error / stay-put | error > 1 px |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (size_t i = 0; i < twins.size(); ++i) {
      const Sums& s = sums[i];
      const double n = s.moved > 0 ? static_cast<double>(s.moved) : 1.0;
      std::printf("| %.0f mm | %.0f mm | %.0f° | %ld | %.2f | %.2f | %.2f | %.0f %% |\n", twins[i].arm_mm,
                  twins[i].object_mm, twins[i].yaw_deg, s.moved, s.stay_put / n, s.error / n,
                  s.stay_put > 0 ? s.error / s.stay_put : 0.0, 100.0 * s.over_1px / n);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "sim_sensitivity: %s\n", e.what());
    return 1;
  }
  return 0;
}
