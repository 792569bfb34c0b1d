#include "vmpc/sim/scene.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <memory>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/field_list.h"

namespace vmpc::sim {
namespace {

using vmpc::testing::ErrorOf;

TEST(Scene, XmlCompiles) {
  SceneOptions o;
  o.objects.count = 3;
  const std::string xml = SceneXml(o);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  ASSERT_EQ(mj_makeEmptyFileVFS(vfs.get(), "s.xml", static_cast<int>(xml.size())), 0);
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "s.xml")], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML("s.xml", vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->ncam, 2);
  EXPECT_EQ(m->nu, 6);
  EXPECT_EQ(m->nsensor, 2);
  EXPECT_GE(mj_name2id(m, mjOBJ_BODY, "obj2"), 0);
  mj_deleteModel(m);
}

TEST(Scene, BadConfigsAreClearErrors) {
  SceneOptions o;
  o.objects.count = 0;
  EXPECT_EQ(ErrorOf([&] { ValidateScene(o); }), "scene.objects.count must be in [1, 8], got 0");
  o = SceneOptions();
  o.cameras.push_back(o.cameras[0]);
  EXPECT_EQ(ErrorOf([&] { ValidateScene(o); }), "scene.cameras: camera 'front' is listed twice");
  o = SceneOptions();
  o.cameras[1].lookat = o.cameras[1].position;
  o.cameras[1].lookat[2] -= 1;
  EXPECT_EQ(ErrorOf([&] { ValidateScene(o); }), "camera 'side' looks straight along the vertical; tilt it a little");
  o = SceneOptions();
  o.objects.length_min = 0.2;
  EXPECT_EQ(ErrorOf([&] { ValidateScene(o); }),
            "scene.objects: need 0 < length_min <= length_max, got 0.2 and 0.1");
  o = SceneOptions();
  o.finger_open = 0.05;
  EXPECT_EQ(ErrorOf([&] { ValidateScene(o); }),
            "sim.finger_open must be in [0, 0.034] m (0 = wide open, 0.034 = touching), got 0.05");
}

TEST(Scene, SampledObjectsRespectRangesAndSeparation) {
  SceneOptions o;
  o.objects.count = 3;
  Rng a(11), b(11);
  const auto s = SampleObjects(o, a);
  const auto t = SampleObjects(o, b);
  ASSERT_EQ(s.size(), 3u);
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s[i].x, t[i].x);
    EXPECT_GE(s[i].length_a, 0.03);
    EXPECT_LE(s[i].length_b, 0.10);
    for (double c : s[i].rgb_a) EXPECT_GE(c, 0.3);
    EXPECT_LE(std::abs(s[i].x), 0.2 - 0.04 + 1e-12);
    for (size_t j = 0; j < i; ++j) EXPECT_GE(std::hypot(s[i].x - s[j].x, s[i].y - s[j].y), 0.10);
  }
}

TEST(Scene, TheObjectOptionsRoundTripThroughTheirFieldList) {
  ObjectOptions o;
  o.count = 3;
  o.width = 0.04;
  o.placement_margin = 0.05;
  vmpc::testing::ExpectFieldListRoundTrip(o, "sim.objects.placement_margin", "sim.objects.colour");
}

}  // namespace
}  // namespace vmpc::sim
