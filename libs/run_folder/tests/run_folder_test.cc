#include "vmpc/run_folder/run_folder.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>

#include "vmpc/core/fs.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc {
namespace {
namespace fs = std::filesystem;

TEST(RunFolder, SavesTheWeightsAndTheTomlAndLoadsThemBackEqual) {
  vmpc::testing::TempDir dir;
  torch::manual_seed(3);
  torch::nn::Linear saved(4, 3), loaded(4, 3);
  const RunFolder folder{"predictor"};
  folder.Save(dir.path() + "/run", *saved, "[model]\nwidth = 4\n");
  EXPECT_EQ(ReadTextFile(dir.path() + "/run/predictor.toml"), "[model]\nwidth = 4\n");
  EXPECT_EQ(folder.RequireFiles(dir.path() + "/run"), dir.path() + "/run/predictor.toml");
  folder.LoadWeights(dir.path() + "/run", *loaded);
  EXPECT_TRUE(torch::equal(saved->weight, loaded->weight));
  EXPECT_TRUE(torch::equal(saved->bias, loaded->bias));
  for (const auto& e : fs::directory_iterator(dir.path() + "/run"))  // nothing but the two files
    EXPECT_TRUE(e.path().filename() == "model.pt" || e.path().filename() == "predictor.toml") << e.path();
}

TEST(RunFolder, ReadsAndWritesTheFilesOfTorchSaveAndTorchLoad) {
  // the run folders written before this module (torch::save) load as they are
  vmpc::testing::TempDir dir;
  torch::manual_seed(4);
  torch::nn::Linear old(2, 5), now(2, 5), back(2, 5);
  torch::save(old, dir.path() + "/model.pt");
  WriteTextFile(dir.path() + "/registration.toml", "");
  const RunFolder folder{"registration"};
  folder.LoadWeights(dir.path(), *now);
  EXPECT_TRUE(torch::equal(old->weight, now->weight));
  folder.Save(dir.path(), *now, "");
  torch::load(back, dir.path() + "/model.pt");
  EXPECT_TRUE(torch::equal(old->weight, back->weight));
}

TEST(RunFolder, AMissingFileOrWeightsOfAnotherNetworkAreNamed) {
  vmpc::testing::TempDir dir;
  const RunFolder folder{"registration"};
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { folder.RequireFiles(dir.path()); }),
            dir.path() + " is not a registration run folder (needs model.pt and registration.toml; train one with "
                         "`vmpc train-registration`)");
  torch::nn::Linear linear(2, 3);
  torch::nn::BatchNorm1d other(3);  // its running statistics are not in the file
  folder.Save(dir.path(), *linear, "");
  fs::remove(dir.path() + "/registration.toml");
  EXPECT_NE(vmpc::testing::ErrorOf([&] { folder.RequireFiles(dir.path()); }).find("is not a registration run folder"),
            std::string::npos);
  const std::string e = vmpc::testing::ErrorOf([&] { folder.LoadWeights(dir.path(), *other); });
  EXPECT_EQ(e.rfind(dir.path() + "/model.pt: cannot load the weights (", 0), 0u) << e;
  EXPECT_NE(e.find("); does it match " + dir.path() + "/registration.toml?"), std::string::npos) << e;
}

}  // namespace
}  // namespace vmpc
