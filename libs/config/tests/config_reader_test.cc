#include "vmpc/config/config_reader.h"

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/core/fs.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc {
namespace {

constexpr const char* kToml = R"(
seed = 7
[explore]
sigma_xy = 0.035
repeat = 3
cameras = ["front", "side"]
)";

using vmpc::testing::ErrorOf;

TEST(ConfigReader, ReadsTypedValuesAndDefaults) {
  auto cfg = ConfigReader::FromString(kToml, "test.toml");
  EXPECT_EQ(cfg.Get<int>("seed", 0), 7);
  EXPECT_DOUBLE_EQ(cfg.Get<double>("explore.sigma_xy", 0.0), 0.035);
  EXPECT_DOUBLE_EQ(cfg.Get<double>("explore.repeat", 0.0), 3.0);  // integer accepted as number
  EXPECT_EQ(cfg.Get<std::vector<std::string>>("explore.cameras", {}),
            (std::vector<std::string>{"front", "side"}));
  EXPECT_EQ(cfg.Get<std::string>("robot", "sim"), "sim");
  EXPECT_NO_THROW(cfg.CheckAllUsed());
}

TEST(ConfigReader, UnknownKeyNamesKeyFileAndValidKeys) {
  auto cfg = ConfigReader::FromString(kToml + std::string("sigma_zz = 1\n"), "configs/x.toml");
  cfg.Get<int>("seed", 0);
  cfg.Get<double>("explore.sigma_xy", 0);
  cfg.Get<int>("explore.repeat", 0);
  cfg.Get<std::vector<std::string>>("explore.cameras", {});
  EXPECT_EQ(ErrorOf([&] { cfg.CheckAllUsed(); }),
            "configs/x.toml: unknown key 'explore.sigma_zz'; valid keys in [explore] are: cameras, repeat, "
            "sigma_xy");
}

TEST(ConfigReader, BadTypeNamesKeyAndFile) {
  auto cfg = ConfigReader::FromString("[explore]\nsigma_xy = \"wide\"\n", "configs/x.toml");
  EXPECT_EQ(ErrorOf([&] { cfg.Get<double>("explore.sigma_xy", 0); }),
            "configs/x.toml: key 'explore.sigma_xy' must be a number, got a string 'wide'");
  auto cfg2 = ConfigReader::FromString("n = 2.5\n", "y.toml");
  EXPECT_EQ(ErrorOf([&] { cfg2.Get<int>("n", 0); }), "y.toml: key 'n' must be an integer, got a float 2.5");
  auto cfg3 = ConfigReader::FromString("a = [1, \"x\"]\n", "z.toml");
  EXPECT_EQ(ErrorOf([&] { cfg3.Get<std::vector<double>>("a", {}); }),
            "z.toml: key 'a' must be an array of numbers, got an array [ 1, 'x' ]");
}

TEST(ConfigReader, SyntaxErrorNamesFileAndLine) {
  const std::string msg = ErrorOf([] { ConfigReader::FromString("a = 1\nb = = 2\n", "bad.toml"); });
  EXPECT_EQ(msg.rfind("bad.toml:2:", 0), 0u) << msg;
}

TEST(ConfigReader, CommandLineOverrideWins) {
  auto cfg = ConfigReader::FromString(kToml, "test.toml");
  cfg.Override("explore.sigma_xy=0.05");
  cfg.Override("seed = 11");
  cfg.Override("robot=sawyer");            // not TOML: a bare string
  cfg.Override("explore.cameras=[\"front\"]");
  EXPECT_DOUBLE_EQ(cfg.Get<double>("explore.sigma_xy", 0), 0.05);
  EXPECT_EQ(cfg.Get<int>("seed", 0), 11);
  EXPECT_EQ(cfg.Get<std::string>("robot", ""), "sawyer");
  EXPECT_EQ(cfg.Get<std::vector<std::string>>("explore.cameras", {}), std::vector<std::string>{"front"});
}

TEST(ConfigReader, OverrideErrorsNameTheFlag) {
  ConfigReader cfg;
  EXPECT_EQ(ErrorOf([&] { cfg.Override("novalue"); }), "--set 'novalue' must have the form key.path=value");
  cfg.Override("explore.sigma_xy=abc");
  EXPECT_EQ(ErrorOf([&] { cfg.Get<double>("explore.sigma_xy", 0); }),
            "--set explore.sigma_xy (overriding <defaults>): key 'explore.sigma_xy' must be a number, got a "
            "string 'abc'");
  cfg.Override("explore.typo=1");
  EXPECT_EQ(ErrorOf([&] { cfg.CheckAllUsed(); }),
            "--set explore.typo: unknown key 'explore.typo'; valid keys in [explore] are: sigma_xy");
}

TEST(ConfigReader, EffectiveConfigHasDefaultsAndOverridesAndReparses) {
  testing::TempDir dir;
  WriteTextFile(dir.path() + "/in.toml", kToml);
  auto cfg = ConfigReader::FromFile(dir.path() + "/in.toml");
  cfg.Override("explore.sigma_xy=0.05");
  cfg.Get<double>("explore.sigma_xy", 0);
  cfg.Get<int>("explore.repeat", 0);
  cfg.Get<std::vector<std::string>>("explore.cameras", {});
  cfg.Get<int>("seed", 0);
  cfg.Get<std::string>("robot", "sim");
  cfg.Get<std::vector<std::vector<double>>>("points", {{1.5, 2.0}});
  WriteTextFile(dir.path() + "/effective.toml", cfg.EffectiveToml());

  auto again = ConfigReader::FromFile(dir.path() + "/effective.toml");
  EXPECT_DOUBLE_EQ(again.Get<double>("explore.sigma_xy", 0), 0.05);
  EXPECT_EQ(again.Get<std::string>("robot", ""), "sim");
  EXPECT_EQ(again.Get<int>("seed", 0), 7);
  EXPECT_EQ(again.Get<std::vector<std::vector<double>>>("points", {}),
            (std::vector<std::vector<double>>{{1.5, 2.0}}));
}

TEST(ConfigReader, FingerprintDependsOnValuesNotSource) {
  auto a = ConfigReader::FromString("x = 1\n", "a.toml");
  ConfigReader b;
  b.Override("x=1");
  a.Get<int>("x", 0);
  b.Get<int>("x", 0);
  EXPECT_EQ(a.Fingerprint(), b.Fingerprint());
  const std::string before = a.Fingerprint();
  a.Get<int>("y", 2);  // a default read counts too
  EXPECT_NE(a.Fingerprint(), before);
}

// Out-of-range and non-finite numbers are refused with the reason.
TEST(ConfigReader, NumbersOutOfTheirRangeAreNamed) {
  auto cfg = ConfigReader::FromString("n = 99999999999\nx = nan\nv = [1.0, inf]\n", "c.toml");
  EXPECT_EQ(ErrorOf([&] { cfg.Get<int>("n", 0); }),
            "c.toml: key 'n' must be an integer, got an integer 99999999999 (out of range: -2147483648 to 2147483647)");
  EXPECT_EQ(cfg.Get<std::int64_t>("n", 0), 99999999999);
  EXPECT_EQ(ErrorOf([&] { cfg.Get<double>("x", 0); }),
            "c.toml: key 'x' must be a number, got a float nan (numbers must be finite)");
  EXPECT_EQ(ErrorOf([&] { cfg.Get<std::vector<double>>("v", {}); }),
            "c.toml: key 'v' must be an array of numbers, got an array [ 1.0, inf ] (numbers must be finite)");
}

// include: the base first, this file's keys over it, tables merged key by
// key; nested includes; the same values as one flat file; messages name the
// file that set the key; cycles and missing files refused.
TEST(ConfigReader, IncludeReadsTheBaseUnderThisFile) {
  testing::TempDir dir;
  MakeDirs(dir.path() + "/base");
  WriteTextFile(dir.path() + "/base/deploy.toml", "[deploy]\nsteps = 50\nseed = 0\n[cem]\nsamples = [60, 40]\n");
  WriteTextFile(dir.path() + "/base/mid.toml", "include = \"deploy.toml\"\n[deploy]\nsteps = 120\n");
  WriteTextFile(dir.path() + "/bench.toml",
                "include = \"base/mid.toml\"\n[benchmark]\ntasks = 2\n[deploy]\nseed = 3\n[cem]\nbad = \"x\"\n");
  auto cfg = ConfigReader::FromFile(dir.path() + "/bench.toml");
  EXPECT_EQ(cfg.Get<int>("deploy.steps", 0), 120);
  EXPECT_EQ(cfg.Get<int>("deploy.seed", 0), 3);
  EXPECT_EQ(cfg.Get<std::vector<double>>("cem.samples", {}), (std::vector<double>{60, 40}));
  EXPECT_EQ(cfg.Get<int>("benchmark.tasks", 0), 2);
  auto flat = ConfigReader::FromString(
      "[deploy]\nsteps = 120\nseed = 3\n[cem]\nsamples = [60, 40]\n[benchmark]\ntasks = 2\n", "flat.toml");
  flat.Get<int>("deploy.steps", 0);
  flat.Get<int>("deploy.seed", 0);
  flat.Get<std::vector<double>>("cem.samples", {});
  flat.Get<int>("benchmark.tasks", 0);
  const auto body = [](const std::string& toml) { return toml.substr(toml.find('\n') + 1); };  // past "source: ..."
  EXPECT_EQ(body(cfg.EffectiveToml()), body(flat.EffectiveToml()));
  EXPECT_EQ(cfg.Fingerprint(), flat.Fingerprint());
  EXPECT_EQ(ErrorOf([&] { cfg.CheckAllUsed(); }), dir.path() + "/bench.toml: unknown key 'cem.bad'; valid keys in [cem] "
                                                  "are: samples");
  WriteTextFile(dir.path() + "/base/deploy.toml", "[deploy]\nsteps = 50\nseed = \"zero\"\n");
  auto typed = ConfigReader::FromFile(dir.path() + "/base/mid.toml");
  EXPECT_EQ(ErrorOf([&] { typed.Get<int>("deploy.seed", 0); }),
            dir.path() + "/base/deploy.toml (included by " + dir.path() +
                "/base/mid.toml): key 'deploy.seed' must be an integer, got a string 'zero'");

  WriteTextFile(dir.path() + "/a.toml", "include = \"b.toml\"\n");
  WriteTextFile(dir.path() + "/b.toml", "include = [\"a.toml\"]\n");
  const std::string cycle = ErrorOf([&] { ConfigReader::FromFile(dir.path() + "/a.toml"); });
  EXPECT_NE(cycle.find(": include cycle: "), std::string::npos) << cycle;
  WriteTextFile(dir.path() + "/c.toml", "include = \"gone.toml\"\n");
  EXPECT_EQ(ErrorOf([&] { ConfigReader::FromFile(dir.path() + "/c.toml"); }),
            dir.path() + "/c.toml: include = \"gone.toml\": no such file " + dir.path() + "/gone.toml");
  WriteTextFile(dir.path() + "/d.toml", "include = 3\n");
  EXPECT_EQ(ErrorOf([&] { ConfigReader::FromFile(dir.path() + "/d.toml"); }),
            dir.path() + "/d.toml: include must be a file name or a list of them (relative to this file), got an "
                         "integer 3");
}

TEST(ConfigReader, RequireNamesMissingKey) {
  ConfigReader cfg;
  EXPECT_EQ(ErrorOf([&] { cfg.Require<std::string>("task.goal"); }),
            "<defaults>: required key 'task.goal' is missing (a string)");
}

}  // namespace
}  // namespace vmpc
