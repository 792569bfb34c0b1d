#pragma once
/// The box every commanded target is clipped to, and the action limits;
/// shared by every backend.
///
///   Workspace ws;                           // bounds from the robot's config
///   Target next = ws.Apply(current, action);  // clipped target
///   double z_norm = ws.NormalizedHeight(z);   // 0 at z_lo, 1 at z_hi
#include <array>
#include <string>

namespace vmpc::robot {

/// (x, y, z, yaw) of the end effector.
using Target = std::array<double, 4>;

/// Limits of one action (dx, dy, dz, dyaw) of the robots here, the
/// simulator's and the Sawyer's: ±7 cm, ±20 cm, ±45° (docs/design.md section 2).
inline constexpr Target kActionLow = {-0.07, -0.07, -0.2, -0.785398163397448};
inline constexpr Target kActionHigh = {0.07, 0.07, 0.2, 0.785398163397448};

struct Workspace {
  Target low = {-0.2, -0.2, 0.01, -3.14159265358979};
  Target high = {0.2, 0.2, 0.16, 3.14159265358979};
  /// Limits of one action (dx, dy, dz, dyaw); the data's action bounds.
  Target action_low = kActionLow;
  Target action_high = kActionHigh;

  /// @throws vmpc::Error if any low >= high or an action bound excludes 0.
  void Validate() const;
  /// The action clipped to the action bounds: what a robot executes and what
  /// `collect` stores (the predictor never sees an action the robot cannot do).
  std::array<double, 4> ClipAction(const std::array<double, 4>& action) const;
  /// current + ClipAction(action), clipped to [low, high].
  Target Apply(const Target& current, const std::array<double, 4>& action) const;
  Target Clip(const Target& target) const;
  bool Contains(const Target& target, double tolerance = 1e-9) const;
  /// (z - z_lo) / (z_hi - z_lo), the reflex's wrist height.
  double NormalizedHeight(double z) const;
  /// Every coordinate mapped to [0, 1] over the box.
  Target Normalize(const Target& target) const;
};

/// The fields under a robot's key prefix, "sim.workspace" or
/// "sawyer.workspace" (vmpc/config/fields.h): called from that robot's list.
template <class V>
void VisitWorkspaceFields(V& v, Workspace& w, const std::string& prefix) {
  v((prefix + ".low").c_str(), w.low);
  v((prefix + ".high").c_str(), w.high);
  v((prefix + ".action_low").c_str(), w.action_low);
  v((prefix + ".action_high").c_str(), w.action_high);
}

}  // namespace vmpc::robot
