#include "test_doubles.h"

#include <torch/torch.h>

#include <algorithm>

#include "vmpc/flow/warp.h"
#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/registration/learned_registration.h"
#include "vmpc/sim/sim_robot.h"

namespace vmpc::deploy::testing {

std::unique_ptr<robot::Robot> SimRobotAwayFromTheObject() {
  sim::SimRobotOptions o;
  o.start_near_object = 0;
  return sim::MakeSimRobot(o);
}

void SaveTinyModels(const std::string& dir, std::vector<std::string> cameras, int H) {
  torch::manual_seed(0);
  predictor::VideoPredictor net(predictor::VideoPredictorOptions(static_cast<int64_t>(cameras.size()), H, 64)
                                    .encoder_widths({4, 4, 4}).encoder_lstm({0, 0, 1}).decoder_widths({4, 4})
                                    .num_flows(1));
  predictor::PredictorRunInfo info;
  info.camera_names = cameras;
  info.image_height = H;
  const robot::Workspace ws;
  for (int k = 0; k < 4; ++k) {
    info.action_low[k] = static_cast<float>(ws.action_low[k]);
    info.action_high[k] = static_cast<float>(ws.action_high[k]);
    info.stats.action_std[k] = 0.03;
  }
  for (int k = 0; k < 5; ++k) info.stats.state_std[k] = 0.1;
  predictor::LearnedPredictor::Save(dir + "/pred", net, info);
  registration::RegistrationNet reg(registration::RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4}));
  registration::LearnedRegistration::Save(dir + "/reg", reg, {cameras, H, 64});
}

std::vector<task::Point> GripperPixels(robot::Robot& robot, const robot::State& s) {
  return robot.privileged()->ProjectToCameras({s[0], s[1], s[2]});
}

predictor::PredictorOutput KnownDynamicsPredictor::Predict(const predictor::PredictorInput& in) {
  ++calls;
  const int V = static_cast<int>(robot_.camera_names().size()), H = image_height(), W = image_width();
  predictor::ValidatePredictorInput(in, V, H, W);
  const int64_t B = in.actions.size(0), T = in.actions.size(1);
  const robot::Workspace& ws = robot_.workspace();
  const at::Tensor state = in.state.to(torch::kFloat64).contiguous(), actions = in.actions.to(torch::kFloat64).contiguous();
  auto sa = state.accessor<double, 2>();
  auto aa = actions.accessor<double, 3>();
  auto shifts = torch::empty({B, T, V, 2});
  auto states = torch::empty({B, T, 5});
  auto sh = shifts.accessor<float, 4>();
  auto st = states.accessor<float, 3>();
  for (int64_t b = 0; b < B; ++b) {
    std::array<double, 3> p{sa[b][0], sa[b][1], sa[b][2]};
    const auto p0 = robot_.privileged()->ProjectToCameras(p);
    for (int64_t t = 0; t < T; ++t) {
      for (int k = 0; k < 3; ++k) {
        const double a = std::clamp(aa[b][t][k], ws.action_low[k], ws.action_high[k]);
        p[k] = std::clamp(p[k] + a, ws.low[k], ws.high[k]);
      }
      const auto px = robot_.privileged()->ProjectToCameras(p);
      for (int v = 0; v < V; ++v) {
        sh[b][t][v][0] = static_cast<float>(px[v][0] - p0[v][0]);
        sh[b][t][v][1] = static_cast<float>(px[v][1] - p0[v][1]);
      }
      for (int k = 0; k < 3; ++k) st[b][t][k] = static_cast<float>(p[k]);
      st[b][t][3] = static_cast<float>(sa[b][3] + aa[b][t][3]);
      st[b][t][4] = static_cast<float>(sa[b][4]);
    }
  }
  predictor::PredictorOutput out;
  out.frames = in.context.select(1, 1).unsqueeze(1).expand({B, T, V, 3, H, W});
  out.states = states;
  if (in.distributions.defined()) {
    const int64_t K = in.distributions.size(2);
    // content moves by +shift: warp with the constant flow −shift
    const at::Tensor d = in.distributions.to(torch::kFloat32).unsqueeze(1).expand({B, T, V, K, H, W})
                             .reshape({B * T * V, K, H, W});
    const at::Tensor f = (-shifts).view({B * T * V, 2, 1, 1}).expand({B * T * V, 2, H, W});
    out.distributions = flow::Renormalize(flow::Warp(d, f)).view({B, T, V, K, H, W});
  }
  return out;
}

at::Tensor TrueFlowRegistration::Register(const at::Tensor& sources, const at::Tensor& targets) {
  ++calls;
  const auto f = flows_();
  const int64_t M = sources.size(0);
  auto out = torch::empty({M, 2, sources.size(2), sources.size(3)});
  for (int64_t j = 0; j < M; ++j) {
    out[j][0].fill_(f.at(j)[0]);
    out[j][1].fill_(f.at(j)[1]);
  }
  return out;
}

}  // namespace vmpc::deploy::testing
