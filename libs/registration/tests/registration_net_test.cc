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

TEST(RegistrationNet, BadInputs) {
  RegistrationNet net(RegistrationNetOptions().down_widths({4, 4, 4}).up_widths({4, 4, 4}));
  EXPECT_THROW(net->forward(torch::rand({1, 3, 20, 64}), torch::rand({1, 3, 20, 64})), c10::Error);
  EXPECT_THROW(RegistrationNet(RegistrationNetOptions().down_widths({4, 4})), c10::Error);
}

}  // namespace
}  // namespace vmpc::registration
