// YAML merge keys: yaml-cpp 0.7 does not resolve them, so every reader refuses them by name
// (a config saw a field called "<<", a sensor.yaml lost the merged fields without a word).
#include "pointguard/calibration/yaml_merge_keys.h"

#include <gtest/gtest.h>

#include <fstream>

#include "pointguard/calibration/sensor_yaml.h"
#include "support/scratch_dir.h"

namespace pointguard::calibration {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    RejectYamlMergeKeys(YAML::Load(yaml), "f.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(YamlMergeKeys, AMergeKeyIsRefusedWithItsLine) {
  EXPECT_EQ(ErrorOf("base: &b {d_a: 0.04}\ncontroller:\n  <<: *b\n  k: 1\n"),
            "f.yaml:3: '<<' (a YAML merge key) is not supported (yaml-cpp 0.7 does not resolve it): write the "
            "merged fields out in this map");
  EXPECT_NE(ErrorOf("list:\n  - {a: 1}\n  - <<: {b: 2}\n"), "") << "inside a sequence too";
}

TEST(YamlMergeKeys, QuotedKeysAndAliasesWithoutMergeAreFine) {
  EXPECT_EQ(ErrorOf("'<<': 1\nb: &x [1, 2]\nc: *x\n"), "");
  EXPECT_EQ(ErrorOf(""), "");
  // An alias bomb is walked within a budget, not for ever.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  EXPECT_EQ(ErrorOf(bomb), "");
}

TEST(YamlMergeKeys, SensorYamlRefusesThem) {
  const pointguard::testing::ScratchDir dir;
  const std::filesystem::path path = dir.path() / "sensor.yaml";
  std::ofstream(path) << "defaults: &d {rate_hz: 20}\ncamera:\n  <<: *d\n";
  try {
    ReadSensorYaml(path);
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ":3: '<<' (a YAML merge key) is not supported"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pointguard::calibration
