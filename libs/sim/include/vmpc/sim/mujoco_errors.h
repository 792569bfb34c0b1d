#pragma once
/// MuJoCo's error and warning handlers: errors throw vmpc::Error instead of
/// printing "Press Enter to exit" and calling exit(1); warnings are logged.
/// The simulator installs them before it loads a model; idempotent.
///
///   vmpc::sim::InstallMujocoHandlers();
namespace vmpc::sim {

void InstallMujocoHandlers();

}  // namespace vmpc::sim
