#include "vmpc/registration/learned_registration.h"

#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "vmpc/config/config_reader.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/text.h"

namespace vmpc::registration {
namespace fs = std::filesystem;

LearnedRegistration::LearnedRegistration(RegistrationNet net, RegistrationRunInfo info, torch::Device device)
    : net_(std::move(net)), info_(std::move(info)), device_(device) {
  net_->to(device_);
  net_->eval();
}

void LearnedRegistration::Save(const std::string& dir, RegistrationNet& net, const RegistrationRunInfo& info) {
  MakeDirs(dir);
  AtomicFile model((fs::path(dir) / "model.pt").string());
  torch::save(net, model.temp_path());
  model.Commit();
  std::ostringstream t;
  t << "# vmpc registration run: what deploy needs besides model.pt\n[model]\ndown_widths = "
    << ListString(net->options.down_widths()) << "\nup_widths = " << ListString(net->options.up_widths())
    << "\nkernel_size = " << net->options.kernel_size()
    << "\nskip_connections = " << (net->options.skip_connections() ? "true" : "false") << "\n\n[data]\ncamera_names = [";
  for (size_t i = 0; i < info.camera_names.size(); ++i) t << (i ? ", " : "") << '"' << info.camera_names[i] << '"';
  t << "]\nimage_height = " << info.image_height << "\nimage_width = " << info.image_width << "\n";
  WriteTextFile((fs::path(dir) / "registration.toml").string(), t.str());
}

std::unique_ptr<LearnedRegistration> LearnedRegistration::Load(const std::string& dir, torch::Device device) {
  const std::string toml = (fs::path(dir) / "registration.toml").string(), model = (fs::path(dir) / "model.pt").string();
  VMPC_CHECK(fs::exists(toml) && fs::exists(model), dir, " is not a registration run folder (needs model.pt and "
                                                         "registration.toml; train one with `vmpc train-registration`)");
  auto cfg = ConfigReader::FromFile(toml);
  RegistrationNetOptions o;
  o.down_widths(cfg.Require<std::vector<std::int64_t>>("model.down_widths"));
  o.up_widths(cfg.Require<std::vector<std::int64_t>>("model.up_widths"));
  o.kernel_size(cfg.Require<std::int64_t>("model.kernel_size"));
  o.skip_connections(cfg.Get<bool>("model.skip_connections", false));  // older run folders: the paper's net
  RegistrationRunInfo info;
  info.camera_names = cfg.Require<std::vector<std::string>>("data.camera_names");
  info.image_height = cfg.Require<int>("data.image_height");
  info.image_width = cfg.Require<int>("data.image_width");
  cfg.CheckAllUsed();
  CheckOptions(o, toml);
  VMPC_CHECK(info.image_height >= 8 && info.image_width >= 8 && info.image_height % 8 == 0 && info.image_width % 8 == 0,
             toml, ": [data] image_height and image_width must be multiples of 8 (the network halves them 3 times), got ",
             info.image_height, "x", info.image_width);
  RegistrationNet net(o);
  try {
    torch::load(net, model);
  } catch (const c10::Error& e) {
    Fail(model, ": cannot load the weights (", e.what_without_backtrace(), "); does it match ", toml, "?");
  }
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
