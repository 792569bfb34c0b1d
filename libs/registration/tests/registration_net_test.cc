#include "vmpc/registration/registration_net.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::registration {
namespace {

TEST(RegistrationNet, ShapesForSmallAndPaperWidths) {
  RegistrationNet small(RegistrationNetOptions().down_widths({8, 16, 32}).up_widths({16, 8, 8}));
  auto f = small->forward(torch::rand({3, 3, 48, 64}), torch::rand({3, 3, 48, 64}));
  EXPECT_EQ(f.sizes(), (std::vector<int64_t>{3, 2, 48, 64}));
  RegistrationNet paper;  // the authors' 128/256/512, 256/128/64
  EXPECT_EQ(paper->forward(torch::rand({1, 3, 48, 64}), torch::rand({1, 3, 48, 64})).sizes(),
            (std::vector<int64_t>{1, 2, 48, 64}));
  EXPECT_GT(paper->Macs(48, 64), small->Macs(48, 64));
}

TEST(RegistrationNet, SkipConnectionsFeedEachResolutionsDownConvolutionToTheUpPath) {
  RegistrationNet net(RegistrationNetOptions().down_widths({4, 8, 8}).up_widths({8, 4, 4}).skip_connections(true));
  EXPECT_EQ(net->forward(torch::rand({2, 3, 16, 24}), torch::rand({2, 3, 16, 24})).sizes(),
            (std::vector<int64_t>{2, 2, 16, 24}));
  // inputs: up 1 gets 8 + 8 channels, up 2 4 + 8, the head 4 + 4
  EXPECT_EQ(net->up[1]->as<torch::nn::Conv2d>()->weight.size(1), 16);
  EXPECT_EQ(net->up[2]->as<torch::nn::Conv2d>()->weight.size(1), 12);
  EXPECT_EQ(net->head->weight.size(1), 8);
  // by hand at 16x24, 3x3: down 384·6·4 + 96·4·8 + 24·8·8, up 6·8·8 + 24·16·4 + 96·12·4, head 384·8·2, all ×9
  EXPECT_DOUBLE_EQ(net->Macs(16, 24), 238464.0);
  // without them the head sees the up path only
  RegistrationNet plain(RegistrationNetOptions().down_widths({4, 8, 8}).up_widths({8, 4, 4}));
  EXPECT_EQ(plain->head->weight.size(1), 4);
  EXPECT_LT(plain->Macs(16, 24), net->Macs(16, 24));
}

// A net with skip connections warm-started from one without computes the
// same flow (the skip channels' weights are zero) and trains on from there.
TEST(RegistrationNet, WarmStartAddsSkipConnectionsWithoutChangingTheFlow) {
  torch::manual_seed(1);
  const auto widths = RegistrationNetOptions().down_widths({4, 8, 8}).up_widths({8, 4, 4});
  RegistrationNet plain(widths);
  {
    torch::NoGradGuard g;
    plain->head->weight.normal_(0, 0.5);  // a flow far from zero
  }
  RegistrationNet skips(RegistrationNetOptions(widths).skip_connections(true));
  WarmStart(*skips, *plain);
  const auto a = torch::rand({2, 3, 16, 24}), b = torch::rand({2, 3, 16, 24});
  const auto want = plain->forward(a, b);
  EXPECT_GT(want.abs().max().item<double>(), 0.1);
  EXPECT_TRUE(torch::allclose(skips->forward(a, b), want, 1e-5, 1e-6));
  skips->forward(a, b).pow(2).sum().backward();  // the skip channels' weights learn
  EXPECT_GT(skips->head->weight.grad().narrow(1, 4, 4).abs().sum().item<double>(), 0.0);
  RegistrationNet same(widths);  // equal shapes: a copy
  WarmStart(*same, *plain);
  EXPECT_TRUE(torch::equal(same->forward(a, b), want));
  RegistrationNet wider(RegistrationNetOptions().down_widths({4, 8, 16}).up_widths({8, 4, 4}));
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { WarmStart(*wider, *plain); }),
            "registration warm start: parameter 'down.2.weight' is [8, 8, 3, 3] in the network to start from and [16, "
            "8, 3, 3] here; only the same widths and kernel size, with or without skip connections, can be "
            "warm-started");
}

TEST(RegistrationNet, BadInputs) {
  RegistrationNet net(RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4}));
  EXPECT_THROW(net->forward(torch::rand({1, 3, 20, 64}), torch::rand({1, 3, 20, 64})), c10::Error);
  EXPECT_THROW(RegistrationNet(RegistrationNetOptions().down_widths({4, 4})), Error);
}

TEST(RegistrationNet, CheckOptionsNamesTheConfigKey) {
  using vmpc::testing::ErrorOf;
  EXPECT_EQ(ErrorOf([] { CheckOptions(RegistrationNetOptions(), "r.toml"); }), "<no error>");
  EXPECT_EQ(ErrorOf([] { CheckOptions(RegistrationNetOptions().down_widths({}), "r.toml"); }),
            "r.toml: model.down_widths must have 3 entries (the paper's 3 + 3 convolutions), got []");
  EXPECT_EQ(ErrorOf([] { CheckOptions(RegistrationNetOptions().up_widths({4, -1, 4}), "r.toml"); }),
            "r.toml: model.up_widths entries must be 1 to 4096 channels, got [4, -1, 4]");
  EXPECT_EQ(ErrorOf([] { CheckOptions(RegistrationNetOptions().kernel_size(4), "r.toml"); }),
            "r.toml: model.kernel_size must be an odd number from 1 to 15, got 4");
}

}  // namespace
}  // namespace vmpc::registration
