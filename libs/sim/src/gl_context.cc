#include "vmpc/sim/gl_context.h"

#include <dlfcn.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <vector>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"

namespace vmpc::sim {
namespace {

template <typename F>
F Sym(void* lib, const char* name, const char* lib_name) {
  void* p = dlsym(lib, name);
  VMPC_CHECK(p != nullptr, lib_name, " has no symbol ", name);
  return reinterpret_cast<F>(p);
}

class EglContext : public GlContext {
 public:
  EglContext() {
    lib_ = dlopen("libEGL.so.1", RTLD_NOW | RTLD_GLOBAL);
    VMPC_CHECK(lib_ != nullptr, "EGL: cannot load libEGL.so.1 (install libegl1 libegl-mesa0 libgl1-mesa-dri, "
                                "or use render.backend = \"osmesa\"): ", dlerror());
    auto get_proc = Sym<PFNEGLGETPROCADDRESSPROC>(lib_, "eglGetProcAddress", "libEGL");
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(get_proc("eglGetPlatformDisplayEXT"));
    auto initialize = Sym<PFNEGLINITIALIZEPROC>(lib_, "eglInitialize", "libEGL");
    auto choose = Sym<PFNEGLCHOOSECONFIGPROC>(lib_, "eglChooseConfig", "libEGL");
    auto bind_api = Sym<PFNEGLBINDAPIPROC>(lib_, "eglBindAPI", "libEGL");
    auto create = Sym<PFNEGLCREATECONTEXTPROC>(lib_, "eglCreateContext", "libEGL");
    make_current_ = Sym<PFNEGLMAKECURRENTPROC>(lib_, "eglMakeCurrent", "libEGL");
    destroy_ = Sym<PFNEGLDESTROYCONTEXTPROC>(lib_, "eglDestroyContext", "libEGL");
    VMPC_CHECK(get_platform_display != nullptr, "EGL: eglGetPlatformDisplayEXT is not available");
    // surfaceless Mesa: no display server, no pbuffer needed
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    VMPC_CHECK(display_ != EGL_NO_DISPLAY && initialize(display_, &major, &minor),
               "EGL: cannot initialise a surfaceless display (no Mesa EGL driver?)");
    const EGLint attribs[] = {EGL_RED_SIZE,        8,  EGL_GREEN_SIZE,      8,
                              EGL_BLUE_SIZE,       8,  EGL_ALPHA_SIZE,      8,
                              EGL_DEPTH_SIZE,      24, EGL_STENCIL_SIZE,    8,
                              EGL_COLOR_BUFFER_TYPE, EGL_RGB_BUFFER, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                              EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config;
    EGLint count = 0;
    VMPC_CHECK(choose(display_, attribs, &config, 1, &count) && count > 0,
               "EGL: no RGBA8/depth24/stencil8 OpenGL config on the surfaceless display");
    VMPC_CHECK(bind_api(EGL_OPENGL_API), "EGL: cannot bind the desktop OpenGL API");
    context_ = create(display_, config, EGL_NO_CONTEXT, nullptr);
    VMPC_CHECK(context_ != EGL_NO_CONTEXT, "EGL: cannot create an OpenGL context");
    MakeCurrent();
  }
  ~EglContext() override {
    if (context_ != EGL_NO_CONTEXT) {
      make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      destroy_(display_, context_);
    }
  }
  void MakeCurrent() override {
    VMPC_CHECK(make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_), "EGL: eglMakeCurrent failed");
  }
  GlBackend backend() const override { return GlBackend::kEgl; }

 private:
  void* lib_ = nullptr;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  PFNEGLMAKECURRENTPROC make_current_ = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_ = nullptr;
};

class OsmesaContext : public GlContext {
 public:
  OsmesaContext() : buffer_(64 * 64 * 4) {
    lib_ = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_GLOBAL);
    if (!lib_) lib_ = dlopen("libOSMesa.so", RTLD_NOW | RTLD_GLOBAL);
    VMPC_CHECK(lib_ != nullptr, "OSMesa: cannot load libOSMesa.so.8 (install libosmesa6): ", dlerror());
    using Create = OSMesaContext (*)(GLenum, GLint, GLint, GLint, OSMesaContext);
    create_ = Sym<Create>(lib_, "OSMesaCreateContextExt", "libOSMesa");
    make_current_ = Sym<MakeCurrentFn>(lib_, "OSMesaMakeCurrent", "libOSMesa");
    destroy_ = Sym<DestroyFn>(lib_, "OSMesaDestroyContext", "libOSMesa");
    context_ = create_(OSMESA_RGBA, 24, 8, 0, nullptr);
    VMPC_CHECK(context_ != nullptr, "OSMesa: cannot create a context");
    MakeCurrent();
  }
  ~OsmesaContext() override {
    if (context_) destroy_(context_);
  }
  void MakeCurrent() override {
    // MuJoCo renders into its own offscreen framebuffer; this buffer only
    // satisfies OSMesa's need for a default one
    VMPC_CHECK(make_current_(context_, buffer_.data(), GL_UNSIGNED_BYTE, 64, 64), "OSMesa: OSMesaMakeCurrent failed");
  }
  GlBackend backend() const override { return GlBackend::kOsmesa; }

 private:
  using MakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
  using DestroyFn = void (*)(OSMesaContext);
  void* lib_ = nullptr;
  std::vector<unsigned char> buffer_;
  OSMesaContext (*create_)(GLenum, GLint, GLint, GLint, OSMesaContext) = nullptr;
  MakeCurrentFn make_current_ = nullptr;
  DestroyFn destroy_ = nullptr;
  OSMesaContext context_ = nullptr;
};

}  // namespace

GlBackend ParseGlBackend(const std::string& name) {
  if (name == "auto") return GlBackend::kAuto;
  if (name == "egl") return GlBackend::kEgl;
  if (name == "osmesa") return GlBackend::kOsmesa;
  Fail("render.backend '", name, "' is not a GL backend; valid values are: auto, egl, osmesa");
}

const char* GlBackendName(GlBackend backend) {
  switch (backend) {
    case GlBackend::kAuto: return "auto";
    case GlBackend::kEgl: return "egl";
    case GlBackend::kOsmesa: return "osmesa";
  }
  return "?";
}

std::unique_ptr<GlContext> GlContext::Create(GlBackend backend) {
  if (backend == GlBackend::kEgl) return std::make_unique<EglContext>();
  if (backend == GlBackend::kOsmesa) return std::make_unique<OsmesaContext>();
  try {
    return std::make_unique<EglContext>();
  } catch (const Error& e) {
    Logger("sim")->warn("{}; falling back to OSMesa", e.what());
    return std::make_unique<OsmesaContext>();
  }
}

}  // namespace vmpc::sim
