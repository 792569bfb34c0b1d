#include "vmpc/config/fields.h"

#include <gtest/gtest.h>

#include "vmpc/testing/error_of.h"

namespace vmpc {
namespace {

using vmpc::testing::ErrorOf;

// a struct of every supported field type, with every flag
struct Demo {
  int n = 3;
  std::int64_t big = 1 << 20;
  std::uint64_t seed = 0;
  double rate = 1e-3;
  bool on = false;
  std::string name = "flow \"a\"\\b";
  std::vector<std::int64_t> widths = {8, 16};
  std::vector<double> levels;
  std::vector<std::string> cameras = {"front"};
  std::vector<int> horizons = {1, 2};
  std::array<float, 2> low = {-0.07f, -0.2f};
  std::array<double, 2> mean = {0.1, 1.0 / 3.0};
  int height = 48;         // from the data
  std::string init = "u";  // not saved
  bool extra = true;       // added later
};

template <class V>
void VisitFields(V& v, Demo& o) {
  v("model.n", o.n);
  v("model.big", o.big);
  v("train.seed", o.seed);
  v("train.rate", o.rate);
  v("train.on", o.on);
  v("model.name", o.name);
  v("model.widths", o.widths);
  v("model.levels", o.levels);
  v("data.cameras", o.cameras);
  v("data.horizons", o.horizons);
  v("data.low", o.low);
  v("data.mean", o.mean);
  v("data.height", o.height, kFromData);
  v("model.init", o.init, kNotSaved);
  v("model.extra", o.extra, kAddedLater);
}

Demo Changed() {
  Demo d;
  d.n = -4;
  d.big = 1ll << 40;
  d.seed = 12345678901ull;
  d.rate = 0.1 + 0.2;  // needs 17 digits to read back equal
  d.on = true;
  d.name = "cdna\n\"x\"";
  d.widths = {32};
  d.levels = {0.5, 1e-9};
  d.cameras = {"front", "side"};
  d.horizons = {4, 8, 16};
  d.low = {0.0700000003f, -1.0f / 3.0f};
  d.mean = {-2.5, 2.0 / 3.0};
  d.height = 24;
  d.init = "previous";
  d.extra = false;
  return d;
}

TEST(Fields, ARunFolderRoundTripReadsBackEveryValueEqual) {
  const Demo d = Changed();
  const std::string toml = FieldsToml(d);
  auto cfg = ConfigReader::FromString(toml, "run.toml");
  Demo back;
  ReadFields(cfg, back, FieldUse::kRunFolder);
  EXPECT_NO_THROW(cfg.CheckAllUsed());
  EXPECT_EQ(back.n, d.n);
  EXPECT_EQ(back.big, d.big);
  EXPECT_EQ(back.seed, d.seed);
  EXPECT_EQ(back.rate, d.rate);  // exactly
  EXPECT_EQ(back.on, d.on);
  EXPECT_EQ(back.name, d.name);
  EXPECT_EQ(back.widths, d.widths);
  EXPECT_EQ(back.levels, d.levels);
  EXPECT_EQ(back.cameras, d.cameras);
  EXPECT_EQ(back.horizons, d.horizons);
  EXPECT_EQ(back.low, d.low);
  EXPECT_EQ(back.mean, d.mean);
  EXPECT_EQ(back.height, d.height);  // saved, and read from run folders
  EXPECT_EQ(back.init, "u");         // not saved: the default
  EXPECT_EQ(back.extra, d.extra);
  EXPECT_EQ(FieldsToml(back), toml);
  EXPECT_NE(FieldsToml(Demo()), toml);
}

TEST(Fields, TheTomlHasOneTablePerSectionWithItsKeysInDeclarationOrder) {
  Demo d;
  d.levels = {0.25};
  EXPECT_EQ(FieldsToml(d),
            "[model]\nn = 3\nbig = 1048576\nname = \"flow \\\"a\\\"\\\\b\"\nwidths = [8, 16]\nlevels = [0.25]\n"
            "extra = true\n\n[train]\nseed = 0\nrate = 0.001\non = false\n\n[data]\ncameras = [\"front\"]\n"
            "horizons = [1, 2]\nlow = [-0.0700000003, -0.200000003]\nmean = [0.10000000000000001, 0.33333333333333331]\n"
            "height = 48\n");
}

TEST(Fields, AConfigKeepsTheDefaultsOfAbsentKeysAndNeverReadsTheDataDerivedOnes) {
  auto cfg = ConfigReader::FromString("[model]\nn = 7\ninit = \"previous\"\n[train]\nseed = 9\n", "c.toml");
  Demo d;
  ReadFields(cfg, d);
  EXPECT_EQ(d.n, 7);
  EXPECT_EQ(d.seed, 9u);
  EXPECT_EQ(d.init, "previous");
  EXPECT_EQ(d.rate, 1e-3);
  EXPECT_NO_THROW(cfg.CheckAllUsed());
  // a data-derived key in a config is an unknown key
  auto bad = ConfigReader::FromString("[data]\nheight = 24\n", "c.toml");
  ReadFields(bad, d);
  EXPECT_NE(ErrorOf([&] { bad.CheckAllUsed(); }).find("c.toml: unknown key 'data.height'"), std::string::npos);
}

TEST(Fields, UnknownKeysWrongTypesAndMissingKeysAreNamed) {
  Demo d;
  auto unknown = ConfigReader::FromString("[model]\nwidth = [8]\n", "c.toml");
  ReadFields(unknown, d);
  EXPECT_NE(ErrorOf([&] { unknown.CheckAllUsed(); }).find("c.toml: unknown key 'model.width'"), std::string::npos);
  auto type = ConfigReader::FromString("[train]\nrate = \"fast\"\n", "c.toml");
  EXPECT_EQ(ErrorOf([&] { ReadFields(type, d); }), "c.toml: key 'train.rate' must be a number, got a string 'fast'");
  auto negative = ConfigReader::FromString("[train]\nseed = -1\n", "c.toml");
  EXPECT_EQ(ErrorOf([&] { ReadFields(negative, d); }), "c.toml: train.seed must be >= 0, got -1");
  auto count = ConfigReader::FromString("[data]\nlow = [1, 2, 3]\n", "c.toml");
  EXPECT_EQ(ErrorOf([&] { ReadFields(count, d); }), "c.toml: key 'data.low' must have 2 values, got 3");
  // a run folder needs every saved key but those added later
  std::string toml = FieldsToml(Changed());
  const auto extra = toml.find("extra = ");
  auto without_extra =
      ConfigReader::FromString(toml.substr(0, extra) + toml.substr(toml.find('\n', extra) + 1), "run.toml");
  Demo back;
  ReadFields(without_extra, back, FieldUse::kRunFolder);
  EXPECT_TRUE(back.extra);
  const auto at = toml.find("big = ");
  auto without_big = ConfigReader::FromString(toml.substr(0, at) + toml.substr(toml.find('\n', at) + 1), "run.toml");
  EXPECT_EQ(ErrorOf([&] { ReadFields(without_big, back, FieldUse::kRunFolder); }),
            "run.toml: required key 'model.big' is missing (an integer)");
}

// one entry of a table of named entries ([cam.<name>]): keys relative to it
struct Entry {
  std::array<double, 3> position{1, 2, 3};
  double fovy = 45;
  int rows = 0;  // from the data
};

template <class V>
void VisitFields(V& v, Entry& e) {
  v("position", e.position);
  v("fovy", e.fovy);
  v("rows", e.rows, kFromData);
}

TEST(Fields, AnEntryOfANamedTableReadsItsKeysUnderItsPrefix) {
  auto cfg = ConfigReader::FromString("[cam.front]\nfovy = 30\n[cam.top]\nposition = [0, 0, 2]\nrows = 4\n", "c.toml");
  Entry front, top;
  ReadFieldsAt(cfg, "cam.front", front);
  ReadFieldsAt(cfg, "cam.top", top);
  EXPECT_EQ(front.fovy, 30);
  EXPECT_EQ(front.position, (std::array<double, 3>{1, 2, 3}));  // absent: the default
  EXPECT_EQ(top.position, (std::array<double, 3>{0, 0, 2}));
  EXPECT_EQ(top.fovy, 45);
  EXPECT_EQ(top.rows, 0);  // data-derived keys are never read from a config ...
  EXPECT_NE(ErrorOf([&] { cfg.CheckAllUsed(); }).find("c.toml: unknown key 'cam.top.rows'"), std::string::npos);
  auto type = ConfigReader::FromString("[cam.front]\nfovy = \"wide\"\n", "c.toml");
  EXPECT_EQ(ErrorOf([&] { ReadFieldsAt(type, "cam.front", front); }),
            "c.toml: key 'cam.front.fovy' must be a number, got a string 'wide'");
  auto count = ConfigReader::FromString("[cam.front]\nposition = [1, 2]\n", "c.toml");
  EXPECT_EQ(ErrorOf([&] { ReadFieldsAt(count, "cam.front", front); }),
            "c.toml: key 'cam.front.position' must have 3 values, got 2");
}

// a command whose output carries its config's fingerprint (a data set)
struct Job {
  std::uint64_t seed = 0;
  int count = 100;   // run only
  int workers = 1;   // run only
};

template <class V>
void VisitFields(V& v, Job& j) {
  v("job.seed", j.seed);
  v("job.count", j.count, kRunOnly);
  v("job.workers", j.workers, kRunOnly);
}

TEST(Fields, TheRunOnlyFieldsAreReadAfterTheFingerprintAndLeaveItUnchanged) {
  const std::string base = "[job]\nseed = 7\n";
  auto small = ConfigReader::FromString(base + "count = 5\nworkers = 2\n", "c.toml");
  auto large = ConfigReader::FromString(base + "count = 5000\n", "c.toml");
  Job a, b;
  ReadFields(small, a, FieldUse::kConfig, FieldPart::kWithoutRunOnly);
  ReadFields(large, b, FieldUse::kConfig, FieldPart::kWithoutRunOnly);
  EXPECT_EQ(a.seed, 7u);
  EXPECT_EQ(a.count, 100);  // not read yet
  EXPECT_EQ(small.Fingerprint(), large.Fingerprint());
  const std::string print = small.Fingerprint();
  ReadFields(small, a, FieldUse::kConfig, FieldPart::kRunOnly);
  ReadFields(large, b, FieldUse::kConfig, FieldPart::kRunOnly);
  EXPECT_EQ(a.count, 5);
  EXPECT_EQ(a.workers, 2);
  EXPECT_EQ(b.count, 5000);
  EXPECT_NO_THROW(small.CheckAllUsed());
  EXPECT_NE(small.Fingerprint(), print);  // once read, they are in the effective config
  auto other_seed = ConfigReader::FromString("[job]\nseed = 8\n", "c.toml");
  ReadFields(other_seed, b, FieldUse::kConfig, FieldPart::kWithoutRunOnly);
  EXPECT_NE(other_seed.Fingerprint(), print);
}

// kOmittedUnlessSet: a key added after data were fingerprinted without it
struct Before {
  int k = 1;
};
struct After {
  int k = 1;
  double aim = 0;
};
template <class V>
void VisitFields(V& v, Before& o) {
  v("x.k", o.k);
}
template <class V>
void VisitFields(V& v, After& o) {
  v("x.k", o.k);
  v("x.aim", o.aim, kOmittedUnlessSet);
}

TEST(Fields, AKeyOmittedUnlessSetKeepsTheFingerprintsOfConfigsWithoutIt) {
  auto before = ConfigReader::FromString("[x]\nk = 2\n", "a.toml");
  Before b;
  ReadFields(before, b);
  auto after = ConfigReader::FromString("[x]\nk = 2\n", "a.toml");
  After a;
  ReadFields(after, a);
  EXPECT_EQ(after.Fingerprint(), before.Fingerprint());
  EXPECT_EQ(after.EffectiveToml().find("aim"), std::string::npos);
  EXPECT_EQ(a.aim, 0.0);
  // set, it is read, saved and fingerprinted
  auto set = ConfigReader::FromString("[x]\nk = 2\naim = 0.5\n", "b.toml");
  After s;
  ReadFields(set, s);
  EXPECT_EQ(s.aim, 0.5);
  EXPECT_NE(set.EffectiveToml().find("aim = 0.5"), std::string::npos);
  EXPECT_NE(set.Fingerprint(), before.Fingerprint());
  EXPECT_NO_THROW(set.CheckAllUsed());
  // unset, it is still a valid key when a misspelt one is reported
  auto typo = ConfigReader::FromString("[x]\naimm = 0.5\n", "c.toml");
  After t;
  ReadFields(typo, t);
  EXPECT_EQ(ErrorOf([&] { typo.CheckAllUsed(); }), "c.toml: unknown key 'x.aimm'; valid keys in [x] are: aim, k");
}

}  // namespace
}  // namespace vmpc
