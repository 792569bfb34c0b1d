#pragma once
/// A trained network's run folder, one module for every network that deploy
/// loads: `model.pt` (the module's parameters and buffers, written atomically)
/// and `<kind>.toml` (the network's options and what deploy needs besides the
/// weights: cameras, image size, action bounds, normalisation statistics —
/// written and read through the structs' field lists, vmpc/config/fields.h).
///
///   const RunFolder folder{"registration"};           // registration.toml, `vmpc train-registration`
///   folder.Save(dir, *net, FieldsToml(options) + "\n" + FieldsToml(info));
///   auto cfg = ConfigReader::FromFile(folder.RequireFiles(dir));
///   ... ReadFields(cfg, options, FieldUse::kRunFolder) ...
///   folder.LoadWeights(dir, *net);
///
/// LibTorch stays in the .cc: the header only names torch::nn::Module.
#include <string>

namespace torch::nn {
class Module;
}  // namespace torch::nn

namespace vmpc {

struct RunFolder {
  /// predictor, registration: names `<kind>.toml` and `vmpc train-<kind>` in the messages.
  std::string kind;

  std::string toml_path(const std::string& dir) const;
  std::string model_path(const std::string& dir) const;

  /// Writes `model.pt` and `<kind>.toml` into dir (created if missing), each atomically.
  void Save(const std::string& dir, const torch::nn::Module& net, const std::string& toml) const;
  /// @returns the path of `<kind>.toml`.
  /// @throws vmpc::Error "<dir> is not a <kind> run folder (needs model.pt and <kind>.toml; ...)".
  std::string RequireFiles(const std::string& dir) const;
  /// Loads `model.pt` into net (whose options were read from the TOML).
  /// @throws vmpc::Error naming the file when the weights do not fit net.
  void LoadWeights(const std::string& dir, torch::nn::Module& net) const;
};

}  // namespace vmpc
