#include "vmpc/robot/reflex.h"

#include "vmpc/core/error.h"

namespace vmpc::robot {

GraspReflex::GraspReflex(const ReflexOptions& options) : options_(options) {
  VMPC_CHECK(options.zthresh > 0 && options.zthresh < 1, "reflex.zthresh must be in (0, 1), got ", options.zthresh);
}

bool GraspReflex::Update(double z_norm, bool grasping) {
  if (!options_.enabled) return closed_ = false;
  if (z_norm < options_.zthresh)
    closed_ = true;
  else if (closed_ && options_.reopen && !grasping)
    closed_ = false;  // came up empty-handed: open for the next try
  return closed_;
}

}  // namespace vmpc::robot
