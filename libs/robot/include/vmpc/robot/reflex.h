#pragma once
/// The palmar grasp reflex (docs/design.md section 2): the gripper is not an action.
/// It closes when the normalised wrist height drops below `zthresh` and, with
/// `reopen`, opens again once the wrist is above it with nothing grasped.
/// Off: the gripper stays open (pushing data).
///
///   ReflexOptions opts;
///   opts.enabled = true;
///   GraspReflex reflex(opts);
///   bool close = reflex.Update(ws.NormalizedHeight(z), grasping);
namespace vmpc::robot {

struct ReflexOptions {
  bool enabled = false;
  double zthresh = 0.15;  ///< the authors' value on the robot (code)
  bool reopen = true;
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, ReflexOptions& o) {
  v("reflex.enabled", o.enabled);
  v("reflex.zthresh", o.zthresh);
  v("reflex.reopen", o.reopen);
}

class GraspReflex {
 public:
  GraspReflex() = default;
  /// @throws vmpc::Error if zthresh is outside (0, 1).
  explicit GraspReflex(const ReflexOptions& options);
  /// The gripper command after this step: true = closed.
  bool Update(double z_norm, bool grasping);
  bool closed() const { return closed_; }
  void Reset() { closed_ = false; }
  const ReflexOptions& options() const { return options_; }

 private:
  ReflexOptions options_;
  bool closed_ = false;
};

}  // namespace vmpc::robot
