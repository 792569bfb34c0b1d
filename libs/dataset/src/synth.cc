#include "vmpc/dataset/synth.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vmpc/core/error.h"
#include "vmpc/core/hash.h"
#include "vmpc/core/random.h"

namespace vmpc::dataset {

namespace {

/// dz bound: the robots' default action space (robot::Workspace), so that
/// models trained on synthetic data fit the simulated robot.
constexpr double kMaxZ = robot::kActionHigh[2];

struct Square {
  double x, y;  // centre in pixels (camera 0)
  float rgb[3];
};

// Area of [a0, a1] ∩ [b0, b1].
double Overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

// Renders the scene with exact pixel-coverage anti-aliasing, so sub-pixel
// motion changes the image (registration tests need that).
void Render(const std::vector<float>& background, const std::vector<Square>& squares, double size, int H, int W,
            bool mirror, std::uint8_t* out) {
  std::vector<float> img(background);
  for (const Square& sq : squares) {
    const double cx = mirror ? (W - 1) - sq.x : sq.x;
    const double x0 = cx - size / 2, x1 = cx + size / 2, y0 = sq.y - size / 2, y1 = sq.y + size / 2;
    const int c0 = std::max(0, static_cast<int>(std::floor(x0 + 0.5))), c1 = std::min(W - 1, static_cast<int>(std::ceil(x1 + 0.5)));
    const int r0 = std::max(0, static_cast<int>(std::floor(y0 + 0.5))), r1 = std::min(H - 1, static_cast<int>(std::ceil(y1 + 0.5)));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        // pixel (c, r) covers [c - 0.5, c + 0.5] × [r - 0.5, r + 0.5]
        const double a = Overlap(c - 0.5, c + 0.5, x0, x1) * Overlap(r - 0.5, r + 0.5, y0, y1);
        if (a <= 0) continue;
        float* p = &img[(static_cast<std::size_t>(r) * W + c) * 3];
        for (int k = 0; k < 3; ++k) p[k] = static_cast<float>((1 - a) * p[k] + a * sq.rgb[k]);
      }
  }
  for (std::size_t i = 0; i < img.size(); ++i)
    out[i] = static_cast<std::uint8_t>(std::lround(std::clamp(img[i], 0.0f, 1.0f) * 255.0f));
}

std::vector<float> Texture(Rng& rng, int H, int W) {
  // a few random plane waves over a base colour: smooth, but not uniform, so
  // that registration and prediction see structure in the background
  float base[3];
  for (float& b : base) b = static_cast<float>(rng.Uniform(0.15, 0.45));
  struct Wave { double kx, ky, phase, amp[3]; };
  std::vector<Wave> waves(3);
  for (Wave& w : waves) {
    const double angle = rng.Uniform(0, 2 * M_PI), freq = rng.Uniform(0.15, 0.6);
    w.kx = freq * std::cos(angle);
    w.ky = freq * std::sin(angle);
    w.phase = rng.Uniform(0, 2 * M_PI);
    for (double& a : w.amp) a = rng.Uniform(0.02, 0.08);
  }
  std::vector<float> img(static_cast<std::size_t>(H) * W * 3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      for (int k = 0; k < 3; ++k) {
        double v = base[k];
        for (const Wave& w : waves) v += w.amp[k] * std::sin(w.kx * c + w.ky * r + w.phase);
        img[(static_cast<std::size_t>(r) * W + c) * 3 + k] = static_cast<float>(v);
      }
  return img;
}

}  // namespace

void ValidateSynthOptions(const SynthOptions& o) {
  VMPC_CHECK(o.num_cameras == 1 || o.num_cameras == 2, "synth.num_cameras must be 1 or 2, got ", o.num_cameras);
  VMPC_CHECK(o.image_height >= 8 && o.image_width >= 8, "synth image size must be at least 8×8, got ",
             o.image_height, "×", o.image_width);
  VMPC_CHECK(o.num_objects >= 0 && o.num_objects <= 8, "synth.num_objects must be in [0, 8], got ", o.num_objects);
  VMPC_CHECK(o.square_size_px > 0, "synth.square_size_px must be > 0, got ", o.square_size_px);
  VMPC_CHECK(o.pixels_per_meter > 0, "synth.pixels_per_meter must be > 0");
  robot::ValidateExploration(o.explore);
}

std::string SynthConfigHash(const SynthOptions& o) {
  std::ostringstream os;
  os.precision(17);
  const robot::ExplorationOptions& e = o.explore;
  os << "synth1|" << o.num_cameras << '|' << o.image_height << '|' << o.image_width << '|' << e.macro_actions << '|'
     << e.repeat << '|' << o.num_objects << '|' << o.square_size_px << '|' << o.pixels_per_meter << '|'
     << e.sigma_xy << '|' << e.sigma_z << '|' << e.sigma_yaw << '|' << e.max_xy << '|' << e.max_yaw << '|'
     << o.workspace_x << '|' << o.workspace_y;
  return Fnv1a64Hex(os.str());
}

Trajectory SynthTrajectory(const SynthOptions& o, std::int64_t index) {
  ValidateSynthOptions(o);
  Rng rng(DeriveSeed(o.seed, {static_cast<std::uint64_t>(index)}));
  const int H = o.image_height, W = o.image_width, C = o.num_cameras, N = o.num_objects;
  const int steps = o.explore.macro_actions * o.explore.repeat, T = steps + 1;
  const double cx = (W - 1) / 2.0, cy = (H - 1) / 2.0, ppm = o.pixels_per_meter, half = o.square_size_px / 2;

  Trajectory traj;
  TrajectoryMeta& m = traj.meta;
  m.robot = "synthetic";
  m.camera_names = C == 1 ? std::vector<std::string>{"front"} : std::vector<std::string>{"front", "side"};
  m.image_height = H;
  m.image_width = W;
  m.action_low = {static_cast<float>(-o.explore.max_xy), static_cast<float>(-o.explore.max_xy),
                  static_cast<float>(-kMaxZ), static_cast<float>(-o.explore.max_yaw)};
  m.action_high = {static_cast<float>(o.explore.max_xy), static_cast<float>(o.explore.max_xy),
                   static_cast<float>(kMaxZ), static_cast<float>(o.explore.max_yaw)};
  m.reflex = false;
  m.seed = o.seed;
  m.config_hash = SynthConfigHash(o);
  m.created_by = "vmpc synth 0.1.0";
  traj.num_frames = T;
  traj.num_objects = N;

  // scene: per-camera backgrounds, a gripper square and N object squares
  std::vector<std::vector<float>> backgrounds;
  for (int c = 0; c < C; ++c) backgrounds.push_back(Texture(rng, H, W));
  std::vector<Square> squares(N + 1);
  double gx = rng.Uniform(-0.5, 0.5) * o.workspace_x, gy = rng.Uniform(-0.5, 0.5) * o.workspace_y, gz = 0.1, yaw = 0;
  squares[0] = {cx + gx * ppm, cy + gy * ppm, {0.9f, 0.9f, 0.9f}};
  for (int i = 1; i <= N; ++i) {
    Square& s = squares[i];
    for (int attempt = 0; attempt < 50; ++attempt) {
      s.x = rng.Uniform(half + 1, W - 2 - half);
      s.y = rng.Uniform(half + 1, H - 2 - half);
      bool clear = true;
      for (int j = 0; j < i; ++j)
        clear = clear && std::max(std::abs(s.x - squares[j].x), std::abs(s.y - squares[j].y)) > o.square_size_px + 1;
      if (clear) break;
    }
    for (float& v : s.rgb) v = static_cast<float>(rng.Uniform(0.3, 1.0));
    s.rgb[i % 3] = 1.0f;  // saturated in one channel so objects stand out
    s.rgb[(i + 1) % 3] *= 0.4f;
  }

  const std::size_t frame = static_cast<std::size_t>(C) * H * W * 3;
  traj.images.resize(frame * T);
  traj.actions.resize(static_cast<std::size_t>(steps) * kActionDim);
  traj.states.resize(static_cast<std::size_t>(T) * kStateDim);
  traj.gripper_closed.assign(T, 0);
  traj.obj_pixels.resize(static_cast<std::size_t>(T) * C * N * 2);
  traj.obj_poses.resize(static_cast<std::size_t>(T) * N * kPoseDim);

  auto record = [&](int t) {
    for (int c = 0; c < C; ++c)
      Render(backgrounds[c], squares, o.square_size_px, H, W, c == 1, &traj.images[frame * t + static_cast<std::size_t>(c) * H * W * 3]);
    float* st = &traj.states[static_cast<std::size_t>(t) * kStateDim];
    st[0] = static_cast<float>(gx);
    st[1] = static_cast<float>(gy);
    st[2] = static_cast<float>(gz);
    st[3] = static_cast<float>(yaw);
    st[4] = 0.0f;
    for (int i = 0; i < N; ++i) {
      const Square& s = squares[i + 1];
      for (int c = 0; c < C; ++c) {
        float* px = &traj.obj_pixels[((static_cast<std::size_t>(t) * C + c) * N + i) * 2];
        px[0] = static_cast<float>(c == 1 ? (W - 1) - s.x : s.x);
        px[1] = static_cast<float>(s.y);
      }
      float* pose = &traj.obj_poses[(static_cast<std::size_t>(t) * N + i) * kPoseDim];
      pose[0] = static_cast<float>((s.x - cx) / ppm);
      pose[1] = static_cast<float>((s.y - cy) / ppm);
      pose[2] = 0.0f;
      pose[3] = 1.0f;  // identity quaternion (w, x, y, z)
      pose[4] = pose[5] = pose[6] = 0.0f;
    }
  };

  record(0);
  int t = 0;
  // docs/design.md section 2: Gaussian macro-actions, clipped, each repeated — collection's draw
  const std::vector<robot::Action> explored = robot::SampleExploration(o.explore, rng);
  for (int macro = 0; macro < o.explore.macro_actions; ++macro) {
    robot::Action a = explored[static_cast<std::size_t>(macro) * o.explore.repeat];
    a[2] = std::clamp(a[2], -kMaxZ, kMaxZ);  // the synthetic gripper's height range
    for (int rep = 0; rep < o.explore.repeat; ++rep, ++t) {
      float* act = &traj.actions[static_cast<std::size_t>(t) * kActionDim];
      for (int k = 0; k < 4; ++k) act[k] = static_cast<float>(a[k]);
      // the gripper moves, clipped to the workspace
      const double nx = std::clamp(gx + a[0], -o.workspace_x, o.workspace_x);
      const double ny = std::clamp(gy + a[1], -o.workspace_y, o.workspace_y);
      const double dxp = (nx - gx) * ppm, dyp = (ny - gy) * ppm;
      gx = nx;
      gy = ny;
      gz = std::clamp(gz + a[2], 0.0, 0.3);
      yaw = std::clamp(yaw + a[3], -M_PI, M_PI);
      squares[0].x = cx + gx * ppm;
      squares[0].y = cy + gy * ppm;
      // objects the gripper now overlaps are pushed along with it
      for (int i = 1; i <= N; ++i) {
        Square& s = squares[i];
        if (std::abs(s.x - squares[0].x) < o.square_size_px && std::abs(s.y - squares[0].y) < o.square_size_px) {
          s.x = std::clamp(s.x + dxp, half, W - 1 - half);
          s.y = std::clamp(s.y + dyp, half, H - 1 - half);
        }
      }
      record(t + 1);
    }
  }
  return traj;
}

}  // namespace vmpc::dataset
