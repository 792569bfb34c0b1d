#include "vmpc/sim/gl_context.h"

#include <gtest/gtest.h>

#include "vmpc/core/error.h"

namespace vmpc::sim {
namespace {

TEST(GlContext, EglSurfaceless) {
  auto gl = GlContext::Create(GlBackend::kEgl);
  EXPECT_EQ(gl->backend(), GlBackend::kEgl);
  EXPECT_NO_THROW(gl->MakeCurrent());
}

TEST(GlContext, Osmesa) {
  auto gl = GlContext::Create(GlBackend::kOsmesa);
  EXPECT_EQ(gl->backend(), GlBackend::kOsmesa);
}

TEST(GlContext, ParseNamesValidValues) {
  EXPECT_EQ(ParseGlBackend("osmesa"), GlBackend::kOsmesa);
  try {
    ParseGlBackend("glx");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "render.backend 'glx' is not a GL backend; valid values are: auto, egl, osmesa");
  }
}

}  // namespace
}  // namespace vmpc::sim
