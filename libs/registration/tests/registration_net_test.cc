#include "vmpc/registration/registration_net.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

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

TEST(RegistrationNet, BadInputs) {
  RegistrationNet net(RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4}));
  EXPECT_THROW(net->forward(torch::rand({1, 3, 20, 64}), torch::rand({1, 3, 20, 64})), c10::Error);
  EXPECT_THROW(RegistrationNet(RegistrationNetOptions().down_widths({4, 4})), c10::Error);
}

}  // namespace
}  // namespace vmpc::registration
