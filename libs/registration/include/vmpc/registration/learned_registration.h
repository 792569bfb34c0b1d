#pragma once
/// The trained registration network behind the Registration interface, and
/// its run folder: `model.pt` and `registration.toml` (widths, image size,
/// cameras).
#include <torch/types.h>

#include <memory>
#include <string>
#include <vector>

#include "vmpc/core/image.h"
#include "vmpc/registration/registration.h"
#include "vmpc/registration/registration_net.h"

namespace vmpc::registration {

struct RegistrationRunInfo {
  std::vector<std::string> camera_names;
  int image_height = kStoredImageHeight;
  int image_width = kStoredImageWidth;
};

/// The run folder's [data] table (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, RegistrationRunInfo& i) {
  v("data.camera_names", i.camera_names);
  v("data.image_height", i.image_height);
  v("data.image_width", i.image_width);
}

class LearnedRegistration : public Registration {
 public:
  LearnedRegistration(RegistrationNet net, RegistrationRunInfo info, torch::Device device);
  /// @throws vmpc::Error naming the missing or bad file.
  static std::unique_ptr<LearnedRegistration> Load(const std::string& dir, torch::Device device);
  static void Save(const std::string& dir, RegistrationNet& net, const RegistrationRunInfo& info);

  at::Tensor Register(const at::Tensor& sources, const at::Tensor& targets) override;
  int image_height() const override { return info_.image_height; }
  int image_width() const override { return info_.image_width; }
  const RegistrationRunInfo& info() const { return info_; }
  const RegistrationNet& net() const { return net_; }

 private:
  RegistrationNet net_;
  RegistrationRunInfo info_;
  torch::Device device_;
};

}  // namespace vmpc::registration
