#pragma once
/// A headless OpenGL context made by the program, current on the calling
/// thread, for MuJoCo's offscreen renderer.  EGL (Mesa surfaceless) by
/// default, OSMesa as the fallback; both are loaded with dlopen, so the
/// binary links no GL library and MuJoCo's own loader finds whichever is
/// current.
///
///   auto gl = vmpc::sim::GlContext::Create(vmpc::sim::GlBackend::kAuto);
///   // mjr_makeContext(...) on this thread
#include <memory>
#include <string>

namespace vmpc::sim {

enum class GlBackend { kAuto, kEgl, kOsmesa };

/// "auto", "egl", "osmesa".  @throws vmpc::Error naming the valid values.
GlBackend ParseGlBackend(const std::string& name);
const char* GlBackendName(GlBackend backend);

class GlContext {
 public:
  /// Creates a context and makes it current on this thread.  kAuto tries EGL
  /// then OSMesa.  @throws vmpc::Error saying what failed and what to install.
  static std::unique_ptr<GlContext> Create(GlBackend backend);
  virtual ~GlContext() = default;
  /// Makes the context current on the calling thread again.
  virtual void MakeCurrent() = 0;
  virtual GlBackend backend() const = 0;
};

}  // namespace vmpc::sim
