#pragma once
/// SAVP's video discriminator (Lee et al. 2018), trained with the LSGAN
/// objective: 3-D (time × space) convolutions over a clip, one realness
/// score per clip.  Used only while training the predictor (train.gan_weight).
///
///   VideoDiscriminator d(VideoDiscriminatorOptions().widths({16, 32, 64}));
///   torch::Tensor score = d->forward(clips);   // [N, T, 3, H, W] -> [N]
///   auto d_loss = LsganDiscriminatorLoss(d->forward(real), d->forward(fake.detach()));
#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/pimpl.h>

#include <vector>

namespace vmpc::predictor {

struct VideoDiscriminatorOptions {
  /// One strided (1, 2, 2) 3-D convolution per entry, then a 1-channel head.
  TORCH_ARG(std::vector<int64_t>, widths) = std::vector<int64_t>{16, 32, 64};
};

class VideoDiscriminatorImpl : public torch::nn::Module {
 public:
  explicit VideoDiscriminatorImpl(const VideoDiscriminatorOptions& options = {});
  /// clips [N, T, 3, H, W] in [0, 1] -> realness [N] (mean over the score map).
  torch::Tensor forward(const torch::Tensor& clips);

  VideoDiscriminatorOptions options;

 private:
  torch::nn::ModuleList convs{nullptr};
  torch::nn::Conv3d head{nullptr};
};
TORCH_MODULE(VideoDiscriminator);

/// LSGAN (Mao et al. 2017): D minimises ½(D(real) − 1)² + ½D(fake)².
torch::Tensor LsganDiscriminatorLoss(const torch::Tensor& real_scores, const torch::Tensor& fake_scores);
/// ... and G minimises ½(D(fake) − 1)².
torch::Tensor LsganGeneratorLoss(const torch::Tensor& fake_scores);

}  // namespace vmpc::predictor
