#include "vmpc/sim/sim_robot.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"
#include "vmpc/sim/mujoco_errors.h"
#include "vmpc/viz/image.h"

namespace vmpc::sim {
namespace {

using robot::Action;
using robot::Observation;
using robot::StepResult;
using robot::StepStatus;
using robot::Target;

class SimRobot : public robot::Robot, public robot::SimPrivileged, public SimWorld {
 public:
  explicit SimRobot(const SimRobotOptions& o) : o_(o), reflex_(o.reflex) {
    ValidateSimRobotOptions(o);
    InstallMujocoHandlers();
    LoadModel();
    if (o_.render) MakeRenderer();
  }

  ~SimRobot() override {
    if (o_.render) {
      gl_->MakeCurrent();
      mjr_freeContext(&con_);
      mjv_freeScene(&scn_);
    }
    if (d_) mj_deleteData(d_);
    if (m_) mj_deleteModel(m_);
  }

  // --- Robot ---------------------------------------------------------------
  Observation Reset(std::uint64_t seed) override {
    Rng rng(seed);
    mj_resetData(m_, d_);
    const auto objects = SampleObjects(o_.scene, rng);
    ApplyObjects(objects);

    // start pose: next to an object with some probability, else anywhere
    const robot::Workspace& ws = o_.scene.workspace;
    Target start;
    if (rng.Bernoulli(o_.start_near_object)) {
      const auto& obj = objects[rng.Int(0, static_cast<std::int64_t>(objects.size()) - 1)];
      start = {obj.x + rng.Normal(0, o_.start_near_spread), obj.y + rng.Normal(0, o_.start_near_spread),
               ws.low[2] + rng.Uniform(0.0, 0.25) * (ws.high[2] - ws.low[2]), rng.Uniform(-M_PI / 2, M_PI / 2)};
      // not inside the object: start above it if too close
      if (std::hypot(start[0] - obj.x, start[1] - obj.y) < 0.05) start[2] = std::max(start[2], 0.07);
    } else {
      const double z_range = ws.high[2] - ws.low[2];
      start = {rng.Uniform(ws.low[0], ws.high[0]), rng.Uniform(ws.low[1], ws.high[1]),
               rng.Uniform(ws.low[2] + o_.start_height[0] * z_range, ws.low[2] + o_.start_height[1] * z_range),
               rng.Uniform(-M_PI / 2, M_PI / 2)};
    }
    start = ws.Clip(start);
    reflex_.Reset();
    SetFingers(d_, false);
    d_->qfrc_applied[gripper_dof_z_] = m_->body_subtreemass[gripper_body_] * -m_->opt.gravity[2];
    PlaceGripper(start);
    // a start at the objects' height (sim.start_height) inside an object: just above it instead
    if (start[2] < o_.scene.objects.height + 0.02 && GripperTouchesObject()) {
      start[2] = std::min(o_.scene.objects.height + 0.03, ws.high[2]);
      PlaceGripper(start);
    }
    target_ = start;
    const int warnings = d_->warning[mjWARN_BADQACC].number;
    for (int i = 0; i < 150; ++i) mj_step(m_, d_);  // objects settle on the table
    VMPC_CHECK(d_->warning[mjWARN_BADQACC].number == warnings, "sim: the scene was unstable at reset (seed ", seed, ")");
    return Observe();
  }

  void PlaceGripper(const Target& start) {
    for (int k = 0; k < 4; ++k) {
      d_->qpos[gripper_qpos_[k]] = start[k];
      d_->ctrl[k] = start[k];
    }
    mj_forward(m_, d_);
  }

  bool GripperTouchesObject() const {
    const auto is_object = [&](int b) { return m_->body_jntnum[b] == 1 && m_->jnt_type[m_->body_jntadr[b]] == mjJNT_FREE; };
    for (int i = 0; i < d_->ncon; ++i) {
      const int b1 = m_->geom_bodyid[d_->contact[i].geom1], b2 = m_->geom_bodyid[d_->contact[i].geom2];
      const bool g1 = m_->body_rootid[b1] == gripper_body_, g2 = m_->body_rootid[b2] == gripper_body_;
      if ((g1 && is_object(b2)) || (g2 && is_object(b1))) return true;
    }
    return false;
  }

  Observation Observe() override {
    Observation obs;
    obs.state = StateOf(d_, {target_, reflex_});
    obs.gripper_closed = reflex_.closed();
    obs.grasping = Grasping(d_, reflex_);
    if (o_.render) Render(obs);
    return obs;
  }

  StepResult Step(const Action& action) override {
    Control c{target_, reflex_};
    const bool stable = StepPhysics(d_, c, action);
    target_ = c.target;
    reflex_ = c.reflex;
    StepResult r;
    if (!stable) {
      r.status = StepStatus::kStopped;
      r.detail = "physics became unstable (MuJoCo reset the state)";
    }
    r.observation = Observe();
    return r;
  }

  // --- SimWorld ------------------------------------------------------------
  const mjModel* mj_model() const override { return m_; }
  const mjData* mj_data() const override { return d_; }
  Control control() const override { return {target_, reflex_}; }

  bool StepPhysics(mjData* d, Control& c, const Action& action) const override {
    const robot::Workspace& ws = o_.scene.workspace;
    const Target next = ws.Apply(c.target, action);
    const int warnings = d->warning[mjWARN_BADQACC].number;
    for (int s = 0; s < o_.substeps; ++s) {
      const double alpha = static_cast<double>(s + 1) / o_.substeps;
      for (int k = 0; k < 4; ++k) d->ctrl[k] = c.target[k] + alpha * (next[k] - c.target[k]);
      mj_step(m_, d);
    }
    c.target = next;
    // the reflex decides the gripper from the wrist height it reached
    SetFingers(d, c.reflex.Update(ws.NormalizedHeight(d->qpos[gripper_qpos_[2]]), Grasping(d, c.reflex)));
    for (int s = 0; s < o_.settle_steps; ++s) mj_step(m_, d);
    return d->warning[mjWARN_BADQACC].number == warnings;
  }

  robot::State StateOf(const mjData* d, const Control& c) const override {
    robot::State state{};
    for (int k = 0; k < 4; ++k) state[k] = d->qpos[gripper_qpos_[k]];
    state[4] = c.reflex.closed() ? 1.0 : 0.0;
    return state;
  }

  std::vector<int> camera_ids() const override { return cameras_; }

  const robot::Workspace& workspace() const override { return o_.scene.workspace; }
  std::vector<std::string> camera_names() const override {
    std::vector<std::string> names;
    for (const auto& c : o_.scene.cameras) names.push_back(c.name);
    return names;
  }
  int image_height() const override { return o_.image_height; }
  int image_width() const override { return o_.image_width; }
  std::string name() const override { return "sim"; }
  robot::SimPrivileged* privileged() override { return this; }

  // --- SimPrivileged -------------------------------------------------------
  int num_objects() const override { return o_.scene.objects.count; }

  std::vector<robot::Pose> ObjectPoses() const override {
    std::vector<robot::Pose> poses;
    for (int b : object_bodies_) {
      robot::Pose p;
      for (int k = 0; k < 3; ++k) p.position[k] = d_->xpos[3 * b + k];
      for (int k = 0; k < 4; ++k) p.quaternion[k] = d_->xquat[4 * b + k];
      poses.push_back(p);
    }
    return poses;
  }

  std::vector<std::vector<std::array<double, 2>>> ObjectPixels() const override {
    std::vector<std::vector<std::array<double, 2>>> out(cameras_.size());
    for (size_t c = 0; c < cameras_.size(); ++c)
      for (int b : object_bodies_) {
        std::array<double, 2> xy{};
        ProjectPoint(&d_->xpos[3 * b], &d_->cam_xpos[3 * cameras_[c]], &d_->cam_xmat[9 * cameras_[c]],
                     m_->cam_fovy[cameras_[c]], o_.image_height, o_.image_width, xy.data());
        out[c].push_back(xy);
      }
    return out;
  }

  std::vector<std::array<double, 2>> ProjectToCameras(const std::array<double, 3>& world) const override {
    std::vector<std::array<double, 2>> out(cameras_.size());
    for (size_t c = 0; c < cameras_.size(); ++c)
      ProjectPoint(world.data(), &d_->cam_xpos[3 * cameras_[c]], &d_->cam_xmat[9 * cameras_[c]],
                   m_->cam_fovy[cameras_[c]], o_.image_height, o_.image_width, out[c].data());
    return out;
  }

  Observation PlaceObject(int i, const robot::Pose& pose) override {
    VMPC_CHECK(i >= 0 && i < num_objects(), "PlaceObject: object ", i, " does not exist (", num_objects(), " objects)");
    const int adr = m_->jnt_qposadr[object_joints_[i]], dof = m_->jnt_dofadr[object_joints_[i]];
    for (int k = 0; k < 3; ++k) d_->qpos[adr + k] = pose.position[k];
    for (int k = 0; k < 4; ++k) d_->qpos[adr + 3 + k] = pose.quaternion[k];
    for (int k = 0; k < 6; ++k) d_->qvel[dof + k] = 0;
    mj_forward(m_, d_);
    return Observe();
  }

 private:
  void LoadModel() {
    const std::string xml = SceneXml(o_.scene);
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    VMPC_CHECK(mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(xml.size())) == 0, "sim: VFS is full");
    const int f = mj_findFileVFS(vfs.get(), "scene.xml");
    std::memcpy(vfs->filedata[f], xml.data(), xml.size());
    char error[1024] = "";
    m_ = mj_loadXML("scene.xml", vfs.get(), error, sizeof(error));
    mj_deleteVFS(vfs.get());
    VMPC_CHECK(m_ != nullptr, "sim: the generated scene does not compile: ", error);
    d_ = mj_makeData(m_);
    const char* joints[] = {"slide_x", "slide_y", "slide_z", "yaw"};
    for (int k = 0; k < 4; ++k) gripper_qpos_[k] = m_->jnt_qposadr[Id(mjOBJ_JOINT, joints[k])];
    gripper_dof_z_ = m_->jnt_dofadr[Id(mjOBJ_JOINT, "slide_z")];
    gripper_body_ = Id(mjOBJ_BODY, "gripper");
    finger_act_[0] = Id(mjOBJ_ACTUATOR, "act_finger_l");
    finger_act_[1] = Id(mjOBJ_ACTUATOR, "act_finger_r");
    touch_adr_[0] = m_->sensor_adr[Id(mjOBJ_SENSOR, "touch_l")];
    touch_adr_[1] = m_->sensor_adr[Id(mjOBJ_SENSOR, "touch_r")];
    for (int i = 0; i < o_.scene.objects.count; ++i) {
      const std::string n = "obj" + std::to_string(i);
      object_bodies_.push_back(Id(mjOBJ_BODY, n.c_str()));
      object_joints_.push_back(Id(mjOBJ_JOINT, n.c_str()));
      object_geoms_.push_back({Id(mjOBJ_GEOM, (n + "_a").c_str()), Id(mjOBJ_GEOM, (n + "_b").c_str())});
    }
    for (const auto& c : o_.scene.cameras) cameras_.push_back(Id(mjOBJ_CAMERA, c.name.c_str()));
  }

  int Id(mjtObj type, const char* name) const {
    const int id = mj_name2id(m_, type, name);
    VMPC_CHECK(id >= 0, "sim: the scene has no ", name);
    return id;
  }

  void MakeRenderer() {
    gl_ = GlContext::Create(o_.backend);
    mjv_defaultScene(&scn_);
    mjv_defaultOption(&opt_);
    mjr_defaultContext(&con_);
    mjv_makeScene(m_, &scn_, 500);
    mjr_makeContext(m_, &con_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
    VMPC_CHECK(con_.currentBuffer == mjFB_OFFSCREEN, "sim: MuJoCo has no offscreen buffer in this GL context");
    scn_.flags[mjRND_SHADOW] = o_.scene.shadows;
    scn_.flags[mjRND_REFLECTION] = 0;
    scn_.flags[mjRND_SKYBOX] = 0;
    pixels_.resize(static_cast<size_t>(o_.scene.native_height) * o_.scene.native_width * 3);
    Logger("sim")->debug("renderer: {} at {}x{}", GlBackendName(gl_->backend()), o_.scene.native_width,
                         o_.scene.native_height);
  }

  // Shapes, colours and poses of this episode's objects, written into the
  // compiled model (no recompilation, the renderer's context stays valid).
  void ApplyObjects(const std::vector<ObjectSample>& objects) {
    const ObjectOptions& b = o_.scene.objects;
    const double w = b.width, h = b.height;
    for (size_t i = 0; i < objects.size(); ++i) {
      const ObjectSample& s = objects[i];
      // the L: box a along x from the corner, box b along y; origin at the centre of mass
      const double ma = s.length_a / (s.length_a + s.length_b), mb = 1 - ma;
      const double ca[2] = {s.length_a / 2, w / 2}, cb[2] = {w / 2, s.length_b / 2};
      const double com[2] = {ma * ca[0] + mb * cb[0], ma * ca[1] + mb * cb[1]};
      const int ga = object_geoms_[i][0], gb = object_geoms_[i][1];
      const double size_a[3] = {s.length_a / 2, w / 2, h / 2}, size_b[3] = {w / 2, s.length_b / 2, h / 2};
      const double pos_a[3] = {ca[0] - com[0], ca[1] - com[1], 0}, pos_b[3] = {cb[0] - com[0], cb[1] - com[1], 0};
      double inertia[3] = {0, 0, 0};
      for (int g = 0; g < 2; ++g) {
        const int id = g == 0 ? ga : gb;
        const double* size = g == 0 ? size_a : size_b;
        const double* pos = g == 0 ? pos_a : pos_b;
        const double* rgb = g == 0 ? s.rgb_a.data() : s.rgb_b.data();
        const double mass = b.mass * (g == 0 ? ma : mb);
        for (int k = 0; k < 3; ++k) {
          m_->geom_size[3 * id + k] = size[k];
          m_->geom_pos[3 * id + k] = pos[k];
          m_->geom_rgba[4 * id + k] = static_cast<float>(rgb[k]);
        }
        m_->geom_rbound[id] = std::sqrt(size[0] * size[0] + size[1] * size[1] + size[2] * size[2]);
        // box inertia about the centre of mass (parallel axis), diagonal approximation
        const double sx = 2 * size[0], sy = 2 * size[1], sz = 2 * size[2];
        inertia[0] += mass * (sy * sy + sz * sz) / 12 + mass * (pos[1] * pos[1]);
        inertia[1] += mass * (sx * sx + sz * sz) / 12 + mass * (pos[0] * pos[0]);
        inertia[2] += mass * (sx * sx + sy * sy) / 12 + mass * (pos[0] * pos[0] + pos[1] * pos[1]);
      }
      const int body = object_bodies_[i];
      m_->body_mass[body] = b.mass;
      for (int k = 0; k < 3; ++k) {
        m_->body_ipos[3 * body + k] = 0;
        m_->body_inertia[3 * body + k] = inertia[k];
      }
      m_->body_iquat[4 * body] = 1;
      m_->body_iquat[4 * body + 1] = m_->body_iquat[4 * body + 2] = m_->body_iquat[4 * body + 3] = 0;
    }
    // derived constants for the new masses; this evaluates the model at
    // qpos0, so the poses are written after it
    mj_setConst(m_, d_);
    for (size_t i = 0; i < objects.size(); ++i) {
      const ObjectSample& s = objects[i];
      const int adr = m_->jnt_qposadr[object_joints_[i]];
      d_->qpos[adr] = s.x;
      d_->qpos[adr + 1] = s.y;
      d_->qpos[adr + 2] = h / 2 + 0.001;
      d_->qpos[adr + 3] = std::cos(s.yaw / 2);
      d_->qpos[adr + 4] = d_->qpos[adr + 5] = 0;
      d_->qpos[adr + 6] = std::sin(s.yaw / 2);
    }
  }

  void SetFingers(mjData* d, bool closed) const {
    const double q = closed ? o_.scene.finger_closed : o_.scene.finger_open;
    d->ctrl[finger_act_[0]] = q;
    d->ctrl[finger_act_[1]] = q;
  }

  bool Grasping(const mjData* d, const robot::GraspReflex& reflex) const {
    return reflex.closed() && d->sensordata[touch_adr_[0]] > o_.touch_threshold &&
           d->sensordata[touch_adr_[1]] > o_.touch_threshold;
  }

  void Render(Observation& obs) {
    gl_->MakeCurrent();
    const int H = o_.scene.native_height, W = o_.scene.native_width;
    const mjrRect viewport = {0, 0, W, H};
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FIXED;
    for (size_t c = 0; c < cameras_.size(); ++c) {
      cam.fixedcamid = cameras_[c];
      mjv_updateScene(m_, d_, &opt_, nullptr, &cam, mjCAT_ALL, &scn_);
      mjr_render(viewport, &scn_, &con_);
      mjr_readPixels(pixels_.data(), nullptr, viewport, &con_);
      robot::CameraFrame frame;
      frame.name = o_.scene.cameras[c].name;
      frame.stamp = d_->time;
      frame.native = viz::Image(H, W);
      // OpenGL rows are bottom-up
      const size_t row = static_cast<size_t>(W) * 3;
      for (int y = 0; y < H; ++y) std::memcpy(&frame.native.rgb[y * row], &pixels_[(H - 1 - y) * row], row);
      frame.image = (H == o_.image_height && W == o_.image_width)
                        ? frame.native
                        : viz::ResizeArea(frame.native, o_.image_height, o_.image_width);
      obs.cameras.push_back(std::move(frame));
    }
  }

  SimRobotOptions o_;
  robot::GraspReflex reflex_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::unique_ptr<GlContext> gl_;
  mjvScene scn_;
  mjvOption opt_;
  mjrContext con_;
  std::vector<unsigned char> pixels_;
  int gripper_qpos_[4] = {0, 0, 0, 0};
  int gripper_dof_z_ = 0, gripper_body_ = 0;
  int finger_act_[2] = {0, 0}, touch_adr_[2] = {0, 0};
  std::vector<int> object_bodies_, object_joints_, cameras_;
  std::vector<std::array<int, 2>> object_geoms_;
  Target target_{};
};

}  // namespace

void ValidateSimRobotOptions(const SimRobotOptions& o) {
  ValidateScene(o.scene);
  VMPC_CHECK(o.image_height >= 8 && o.image_width >= 8, "robot image size must be at least 8×8, got ", o.image_height,
             "×", o.image_width);
  VMPC_CHECK(o.scene.native_height * o.image_width == o.scene.native_width * o.image_height,
             "render native size ", o.scene.native_height, "×", o.scene.native_width,
             " must have the aspect ratio of the stored size ", o.image_height, "×", o.image_width);
  VMPC_CHECK(o.scene.native_height >= o.image_height, "render native size must be at least the stored size");
  VMPC_CHECK(o.substeps >= 1 && o.settle_steps >= 0, "sim.substeps must be >= 1 and sim.settle_steps >= 0");
  VMPC_CHECK(o.start_near_object >= 0 && o.start_near_object <= 1, "sim.start_near_object must be a probability, got ",
             o.start_near_object);
  VMPC_CHECK(o.start_height[0] >= 0 && o.start_height[0] <= o.start_height[1] && o.start_height[1] <= 1,
             "sim.start_height must be [low, high] with 0 <= low <= high <= 1 (fractions of the workspace's z range), "
             "got [", o.start_height[0], ", ", o.start_height[1], "]");
}

std::unique_ptr<robot::Robot> MakeSimRobot(const SimRobotOptions& options) { return std::make_unique<SimRobot>(options); }

const SimWorld* AsSimWorld(const robot::Robot& robot) { return dynamic_cast<const SimRobot*>(&robot); }

bool ProjectPoint(const double p[3], const double pos[3], const double xmat[9], double fovy_deg, int H, int W,
                  double out[2]) {
  const double rel[3] = {p[0] - pos[0], p[1] - pos[1], p[2] - pos[2]};
  // camera axes are the columns of xmat
  double c[3];
  for (int a = 0; a < 3; ++a) c[a] = rel[0] * xmat[a] + rel[1] * xmat[3 + a] + rel[2] * xmat[6 + a];
  const double depth = -c[2];
  const double f = 0.5 * H / std::tan(0.5 * fovy_deg * M_PI / 180.0);
  // continuous image coordinates (0 at the top-left corner), then pixel centres
  out[0] = 0.5 * W + f * c[0] / depth - 0.5;
  out[1] = 0.5 * H - f * c[1] / depth - 0.5;
  return depth > 0;
}

}  // namespace vmpc::sim
