#include "vmpc/registration/registration_net.h"

#include <torch/torch.h>

#include "vmpc/core/error.h"
#include "vmpc/core/text.h"

namespace vmpc::registration {
namespace F = torch::nn::functional;

namespace {
// channels into the layer after up-sampling convolution i: its output, and
// with skip connections the down-sampling convolution of that resolution
int64_t ChannelsAfterUp(const RegistrationNetOptions& o, size_t i) {
  return o.up_widths()[i] + (o.skip_connections() ? o.down_widths()[o.down_widths().size() - 1 - i] : 0);
}
}  // namespace

void CheckOptions(const RegistrationNetOptions& o, const std::string& where) {
  for (const auto& [key, widths] : {std::pair{"down_widths", o.down_widths()}, std::pair{"up_widths", o.up_widths()}}) {
    VMPC_CHECK(widths.size() == 3, where, ": model.", key, " must have 3 entries (the paper's 3 + 3 convolutions), got ",
               ListString(widths));
    for (int64_t w : widths)
      VMPC_CHECK(w >= 1 && w <= 4096, where, ": model.", key, " entries must be 1 to 4096 channels, got ", ListString(widths));
  }
  VMPC_CHECK(o.kernel_size() >= 1 && o.kernel_size() <= 15 && o.kernel_size() % 2 == 1, where,
             ": model.kernel_size must be an odd number from 1 to 15, got ", o.kernel_size());
}

RegistrationNetImpl::RegistrationNetImpl(const RegistrationNetOptions& o) : options(o) {
  CheckOptions(o, "RegistrationNet");  // the one place the options are validated
  const int64_t k = o.kernel_size();
  auto conv = [k](int64_t in, int64_t out) { return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, k).padding(k / 2)); };
  down = register_module("down", torch::nn::ModuleList());
  up = register_module("up", torch::nn::ModuleList());
  int64_t in = 6;
  for (int64_t w : o.down_widths()) {
    down->push_back(conv(in, w));
    in = w;
  }
  for (size_t i = 0; i < o.up_widths().size(); ++i) {
    up->push_back(conv(in, o.up_widths()[i]));
    in = ChannelsAfterUp(o, i);
  }
  head = register_module("head", conv(in, 2));
  torch::NoGradGuard g;
  head->weight.mul_(0.1);  // start near the zero flow
  head->bias.zero_();
}

torch::Tensor RegistrationNetImpl::forward(const torch::Tensor& a, const torch::Tensor& b) {
  TORCH_CHECK(a.dim() == 4 && a.sizes() == b.sizes() && a.size(1) == 3, "RegistrationNet: a and b must be [M, 3, H, W] of "
              "one size, got ", a.sizes(), " and ", b.sizes());
  TORCH_CHECK(a.size(2) % 8 == 0 && a.size(3) % 8 == 0, "RegistrationNet: H and W must be divisible by 8, got ", a.size(2),
              "x", a.size(3));
  auto h = torch::cat({a, b}, 1);
  auto resize = [](const torch::Tensor& x, double s) {
    return F::interpolate(x, F::InterpolateFuncOptions()
                                 .scale_factor(std::vector<double>{s, s})
                                 .mode(torch::kBilinear)
                                 .align_corners(false)
                                 .recompute_scale_factor(false));
  };
  std::vector<torch::Tensor> skips;
  for (const auto& m : *down) {
    h = torch::leaky_relu(m->as<torch::nn::Conv2d>()->forward(h), 0.1);
    if (options.skip_connections()) skips.push_back(h);
    h = resize(h, 0.5);
  }
  for (const auto& m : *up) {
    h = resize(torch::leaky_relu(m->as<torch::nn::Conv2d>()->forward(h), 0.1), 2.0);
    if (options.skip_connections()) {
      h = torch::cat({h, skips.back()}, 1);
      skips.pop_back();
    }
  }
  return head(h);
}

double RegistrationNetImpl::Macs(int64_t H, int64_t W) const {
  const double k2 = static_cast<double>(options.kernel_size() * options.kernel_size());
  double px = static_cast<double>(H * W), in = 6, macs = 0;
  for (int64_t w : options.down_widths()) {
    macs += px * in * w * k2;
    in = w;
    px /= 4;
  }
  for (size_t i = 0; i < options.up_widths().size(); ++i) {
    macs += px * in * options.up_widths()[i] * k2;
    in = ChannelsAfterUp(options, i);
    px *= 4;
  }
  return macs + px * in * 2 * k2;
}

void RegistrationNetImpl::pretty_print(std::ostream& s) const {
  s << "vmpc::RegistrationNet(down=[";
  for (size_t i = 0; i < options.down_widths().size(); ++i) s << (i ? ", " : "") << options.down_widths()[i];
  s << "], up=[";
  for (size_t i = 0; i < options.up_widths().size(); ++i) s << (i ? ", " : "") << options.up_widths()[i];
  s << "]" << (options.skip_connections() ? ", skip connections" : "") << ")";
}

void WarmStart(RegistrationNetImpl& to, const RegistrationNetImpl& from) {
  const auto source = from.named_parameters();
  torch::NoGradGuard g;
  for (auto& item : to.named_parameters()) {
    const std::string& name = item.key();
    torch::Tensor& dst = item.value();
    const torch::Tensor* src = source.find(name);
    VMPC_CHECK(src != nullptr, "registration warm start: the network to start from has no parameter '", name, "'");
    if (src->sizes() == dst.sizes()) {
      dst.copy_(*src);
      continue;
    }
    const bool wider_input = src->dim() == 4 && dst.dim() == 4 && src->size(0) == dst.size(0) &&
                             src->size(1) < dst.size(1) && src->size(2) == dst.size(2) && src->size(3) == dst.size(3);
    VMPC_CHECK(wider_input, "registration warm start: parameter '", name, "' is ", src->sizes(),
               " in the network to start from and ", dst.sizes(),
               " here; only the same widths and kernel size, with or without skip connections, can be warm-started");
    dst.zero_();
    dst.narrow(1, 0, src->size(1)).copy_(*src);
  }
}

}  // namespace vmpc::registration
