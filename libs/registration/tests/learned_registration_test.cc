#include "vmpc/registration/learned_registration.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::registration {
namespace {

TEST(LearnedRegistration, SaveLoadIdentical) {
  vmpc::testing::TempDir dir;
  RegistrationNet net(RegistrationNetOptions().down_widths({4, 8, 8}).up_widths({8, 4, 4}));
  RegistrationRunInfo info;
  info.camera_names = {"front"};
  info.image_height = 16;
  info.image_width = 24;
  LearnedRegistration::Save(dir.path(), net, info);
  LearnedRegistration a(net, info, torch::kCPU);
  auto b = LearnedRegistration::Load(dir.path(), torch::kCPU);
  auto s = torch::rand({4, 3, 16, 24}), t = torch::rand({4, 3, 16, 24});
  EXPECT_TRUE(torch::equal(a.Register(s, t), b->Register(s, t)));
  EXPECT_EQ(b->info().camera_names, info.camera_names);
  try {
    b->Register(torch::rand({4, 3, 8, 8}), torch::rand({4, 3, 8, 8}));
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "registration: sources and targets must both be [M, 3, 16, 24]");
  }
}

TEST(LearnedRegistration, SkipConnectionsRoundTrip) {
  // the option is saved: loading builds the same layers (else the weights would not fit)
  vmpc::testing::TempDir dir;
  RegistrationNet net(RegistrationNetOptions().down_widths({4, 8, 8}).up_widths({8, 4, 4}).skip_connections(true));
  LearnedRegistration::Save(dir.path(), net, {{"front", "side"}, 16, 24});
  auto loaded = LearnedRegistration::Load(dir.path(), torch::kCPU);
  auto s = torch::rand({4, 3, 16, 24}), t = torch::rand({4, 3, 16, 24});
  EXPECT_TRUE(torch::equal(LearnedRegistration(net, {{"front", "side"}, 16, 24}, torch::kCPU).Register(s, t),
                           loaded->Register(s, t)));
}

}  // namespace
}  // namespace vmpc::registration
