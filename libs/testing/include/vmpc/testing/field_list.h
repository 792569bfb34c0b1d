#pragma once
/// Checks an options struct's one field list (vmpc/config/fields.h): a struct
/// with changed values is written as TOML and read back equal into a default
/// one, every key used; a misspelt key is refused by name.
#include <string>

#include <gtest/gtest.h>

#include "vmpc/config/fields.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::testing {

/// `changed`: the options with some values off their defaults; `known_key` and
/// `misspelt_key`: a key of the list and one that is not (same section).
template <class Options>
void ExpectFieldListRoundTrip(const Options& changed, const std::string& known_key, const std::string& misspelt_key) {
  const std::string toml = FieldsToml(changed);
  auto cfg = ConfigReader::FromString(toml, "options.toml");
  Options back;
  ReadFields(cfg, back);
  EXPECT_NO_THROW(cfg.CheckAllUsed());
  EXPECT_EQ(FieldsToml(back), toml);
  EXPECT_NE(FieldsToml(Options()), toml) << "the changed options are the defaults: the round trip proves nothing";
  EXPECT_NE(toml.find(known_key.substr(known_key.rfind('.') + 1) + " = "), std::string::npos) << known_key;
  const auto dot = misspelt_key.rfind('.');
  auto unknown = ConfigReader::FromString("[" + misspelt_key.substr(0, dot) + "]\n" + misspelt_key.substr(dot + 1) + " = 1\n",
                                          "options.toml");
  ReadFields(unknown, back);
  EXPECT_NE(ErrorOf([&] { unknown.CheckAllUsed(); }).find("options.toml: unknown key '" + misspelt_key + "'"),
            std::string::npos);
}

}  // namespace vmpc::testing
