#include <gtest/gtest.h>

#include "../command_runner.hpp"

#include <fstream>
#include <sstream>

#include "io/config.hpp"
#include "polygmap/core/error.hpp"

using namespace polygmap;

namespace {
using polygmap::test_util::slurp;

std::string errorOf(const std::string& yaml) {
  Config c;
  try {
    applyConfigYaml(c, YAML::Load(yaml), "user.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// config/default.yaml must hold every parameter with the compiled-in (paper's) defaults.
TEST(Config, DefaultFileMatchesCompiledDefaults) {
  const std::string file = slurp(defaultConfigPath());
  ASSERT_FALSE(file.empty()) << defaultConfigPath();
  EXPECT_EQ(file, documentedConfigYaml(Config()))
      << "regenerate with: polygmap config --defaults > config/default.yaml";
  // Every registered key is in the file, and loading it changes nothing.
  Config c;
  ParamRegistry reg;
  registerConfig(reg, c);
  const auto keys = flattenYamlKeys(YAML::Load(file));
  EXPECT_EQ(keys.size(), reg.entries().size());
  EXPECT_EQ(dumpConfig(loadConfig({defaultConfigPath()})), dumpConfig(Config()));
}

TEST(Config, UnknownKeyNamesFileAndKey) {
  const std::string e = errorOf("robot:\n  thigh_length: 0.3\n");
  EXPECT_NE(e.find("user.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("robot.thigh_length: unknown key"), std::string::npos) << e;
  EXPECT_NE(errorOf("nosuchsection: {a: 1}\n").find("nosuchsection: unknown key"), std::string::npos);
}

TEST(Config, WrongTypeAndRange) {
  EXPECT_NE(errorOf("robot: {thigh: abc}\n").find("robot.thigh: expected a number"), std::string::npos);
  EXPECT_NE(errorOf("sim: {camera: {width: 3.5}}\n").find("sim.camera.width: expected an integer"), std::string::npos);
  const std::string r = errorOf("robot: {thigh: 3}\n");
  EXPECT_NE(r.find("robot.thigh: value 3 out of range [0.1, 0.8]"), std::string::npos) << r;
  EXPECT_NE(errorOf("sim: {walk: {gait: XX}}\n").find("not one of {DS, SS}"), std::string::npos);
  EXPECT_NE(errorOf("sim: {depth_noise: {enabled: maybe}}\n").find("expected true or false"), std::string::npos);
  EXPECT_NE(errorOf("sim: {camera: {position_in_base: [1, 2]}}\n").find("list of 3 numbers"), std::string::npos);
  EXPECT_NE(errorOf("robot: 3\n").find("robot: is a section"), std::string::npos);
  EXPECT_NE(errorOf("robot: {thigh: .nan}\n").find("out of range"), std::string::npos);
}

TEST(Config, CrossRules) {
  EXPECT_NE(errorOf("sim: {camera: {min_range: 5.0, max_range: 4.0}}\n").find("min_range must be <"),
            std::string::npos);
}

TEST(Config, OverrideOnlyNamedKeys) {
  Config c;
  applyConfigYaml(c, YAML::Load("robot: {thigh: 0.3}\nsim: {imu: {rate_hz: 400}}\n"), "user.yaml");
  EXPECT_DOUBLE_EQ(c.robot.thigh, 0.3);
  EXPECT_DOUBLE_EQ(c.sim.imu.rate_hz, 400);
  Config d;
  EXPECT_DOUBLE_EQ(c.robot.shank, d.robot.shank);
  EXPECT_DOUBLE_EQ(c.sim.camera.rate_hz, d.sim.camera.rate_hz);
  applyConfigYaml(c, YAML::Load(""), "empty.yaml");  // an empty file overrides nothing
  EXPECT_DOUBLE_EQ(c.robot.thigh, 0.3);
}

TEST(Config, MissingAndMalformedFiles) {
  try {
    loadConfig({"/nonexistent/cfg.yaml"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cfg.yaml: cannot open"), std::string::npos);
  }
  const std::string path = ::testing::TempDir() + "/bad_config.yaml";
  std::ofstream(path) << "robot: {thigh: [1, 2\n";
  try {
    loadConfig({path});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("invalid YAML"), std::string::npos) << e.what();
  }
}

// A suite case's config.yaml (exactConfigYaml) repeats the run's config bit for bit, also for
// numbers that no 10-digit text holds (computed values) and for strings YAML would misread.
TEST(Config, ExactYamlRepeatsTheConfigBitForBit) {
  Config c = loadConfig({defaultConfigPath()});
  c.robot.thigh = 0.1 + 0.2;                     // 0.30000000000000004
  c.sim.camera.position_in_base.x() = 1.0 / 30;  // 0.03333333333333333
  c.sim.camera.rate_hz = 30.0 + 1e-12;
  c.planning.gait = "SS";
  c.estimation.kinematics.urdf = "my robot: 'v2' # final.urdf";
  const std::string yaml = exactConfigYaml(c);

  Config back;  // the compiled-in defaults, every key overridden by the file
  applyConfigYaml(back, YAML::Load(yaml), "config.yaml");
  ParamRegistry ra, rb;
  registerConfig(ra, c);
  registerConfig(rb, back);
  ASSERT_EQ(ra.entries().size(), rb.entries().size());
  for (size_t i = 0; i < ra.entries().size(); ++i) {
    const auto& a = ra.entries()[i];
    const auto& b = rb.entries()[i];
    ASSERT_EQ(a.key, b.key);
    using T = ParamRegistry::Type;
    switch (a.type) {
      case T::Double: EXPECT_EQ(*std::get<double*>(a.field), *std::get<double*>(b.field)) << a.key; break;
      case T::Int: EXPECT_EQ(*std::get<int*>(a.field), *std::get<int*>(b.field)) << a.key; break;
      case T::Bool: EXPECT_EQ(*std::get<bool*>(a.field), *std::get<bool*>(b.field)) << a.key; break;
      case T::String: EXPECT_EQ(*std::get<std::string*>(a.field), *std::get<std::string*>(b.field)) << a.key; break;
      case T::Vector3: EXPECT_EQ(*std::get<Eigen::Vector3d*>(a.field), *std::get<Eigen::Vector3d*>(b.field)) << a.key; break;
    }
  }
  EXPECT_EQ(back.robot.thigh, 0.1 + 0.2);
  // The 10 digits of dumpConfig (run.json's record) lose the last bits of these numbers.
  Config plain = c;
  plain.estimation.kinematics.urdf = "urdf/humanoid.urdf";  // dumpConfig does not quote strings
  Config rounded;
  applyConfigYaml(rounded, YAML::Load(dumpConfig(plain)), "dump.yaml");
  EXPECT_NE(rounded.robot.thigh, c.robot.thigh);
}
