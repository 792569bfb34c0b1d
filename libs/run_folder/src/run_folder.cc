#include "vmpc/run_folder/run_folder.h"

#include <torch/nn/module.h>
#include <torch/serialize/archive.h>

#include <filesystem>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"

namespace vmpc {
namespace fs = std::filesystem;

std::string RunFolder::toml_path(const std::string& dir) const { return (fs::path(dir) / (kind + ".toml")).string(); }
std::string RunFolder::model_path(const std::string& dir) const { return (fs::path(dir) / "model.pt").string(); }

void RunFolder::Save(const std::string& dir, const torch::nn::Module& net, const std::string& toml) const {
  MakeDirs(dir);
  AtomicFile model(model_path(dir));
  torch::serialize::OutputArchive archive;  // what torch::save(module) writes
  net.save(archive);
  archive.save_to(model.temp_path());
  model.Commit();
  WriteTextFile(toml_path(dir), toml);
}

std::string RunFolder::RequireFiles(const std::string& dir) const {
  const std::string toml = toml_path(dir);
  VMPC_CHECK(fs::exists(toml) && fs::exists(model_path(dir)), dir, " is not a ", kind, " run folder (needs model.pt and ",
             kind, ".toml; train one with `vmpc train-", kind, "`)");
  return toml;
}

void RunFolder::LoadWeights(const std::string& dir, torch::nn::Module& net) const {
  const std::string model = model_path(dir);
  try {
    torch::serialize::InputArchive archive;  // what torch::load(module) reads
    archive.load_from(model);
    net.load(archive);
  } catch (const c10::Error& e) {
    Fail(model, ": cannot load the weights (", e.what_without_backtrace(), "); does it match ", toml_path(dir), "?");
  }
}

}  // namespace vmpc
