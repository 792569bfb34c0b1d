#include "vmpc/registration/learned_registration.h"

#include <torch/torch.h>

#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/run_folder/run_folder.h"

namespace vmpc::registration {
namespace {
const RunFolder kRunFolder{"registration"};  // model.pt + registration.toml
}  // namespace

LearnedRegistration::LearnedRegistration(RegistrationNet net, RegistrationRunInfo info, torch::Device device)
    : net_(std::move(net)), info_(std::move(info)), device_(device) {
  net_->to(device_);
  net_->eval();
}

void LearnedRegistration::Save(const std::string& dir, RegistrationNet& net, const RegistrationRunInfo& info) {
  kRunFolder.Save(dir, *net, "# vmpc registration run: what deploy needs besides model.pt\n" + FieldsToml(net->options) +
                                 "\n" + FieldsToml(info));
}

std::unique_ptr<LearnedRegistration> LearnedRegistration::Load(const std::string& dir, torch::Device device) {
  const std::string toml = kRunFolder.RequireFiles(dir);
  auto cfg = ConfigReader::FromFile(toml);
  RegistrationNetOptions o;
  RegistrationRunInfo info;
  ReadFields(cfg, o, FieldUse::kRunFolder);
  ReadFields(cfg, info, FieldUse::kRunFolder);
  cfg.CheckAllUsed();
  CheckOptions(o, toml);
  VMPC_CHECK(info.image_height >= 8 && info.image_width >= 8 && info.image_height % 8 == 0 && info.image_width % 8 == 0,
             toml, ": [data] image_height and image_width must be multiples of 8 (the network halves them 3 times), got ",
             info.image_height, "x", info.image_width);
  RegistrationNet net(o);
  kRunFolder.LoadWeights(dir, *net);
  return std::make_unique<LearnedRegistration>(net, info, device);
}

at::Tensor LearnedRegistration::Register(const at::Tensor& sources, const at::Tensor& targets) {
  VMPC_CHECK(sources.defined() && sources.dim() == 4 && sources.sizes() == targets.sizes() && sources.size(1) == 3 &&
                 sources.size(2) == info_.image_height && sources.size(3) == info_.image_width,
             "registration: sources and targets must both be [M, 3, ", info_.image_height, ", ", info_.image_width, "]");
  torch::NoGradGuard g;
  return net_->forward(sources.to(device_, torch::kFloat32), targets.to(device_, torch::kFloat32));
}

}  // namespace vmpc::registration
