// YamlReader: strict reading of Config structs and scenario files. Every error names the source,
// the full field path and what was wrong; defaults stay where a key is absent; unknown keys fail.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {
namespace {

/// Runs `f` and returns the ConfigError it throws (fails the test if it throws nothing).
template <typename F>
ConfigError errorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError";
  return ConfigError("<none>", "<none>");
}

TEST(YamlReader, ReadsPresentKeysAndKeepsDefaultsOfAbsentOnes) {
  YamlReader r(YAML::Load("a: 2.5\nn: 7\nflag: true\nname: box"), "cfg.yaml");
  double a = 1.0, absent = -3.0;
  int n = 0;
  bool flag = false;
  std::string name;
  r.get("a", a);
  r.get("n", n);
  r.get("flag", flag);
  r.get("name", name);
  r.get("absent", absent);
  EXPECT_DOUBLE_EQ(a, 2.5);
  EXPECT_EQ(n, 7);
  EXPECT_TRUE(flag);
  EXPECT_EQ(name, "box");
  EXPECT_DOUBLE_EQ(absent, -3.0);
  EXPECT_NO_THROW(r.finish());
}

TEST(YamlReader, UnknownKeyIsNamedWithItsPathAndSource) {
  YamlReader r(YAML::Load("uav: {mass_kg: 1.0, v_max: 2.0}"), "sim.yaml");
  YamlReader u = r.child("uav");
  double m = 0;
  u.get("mass_kg", m);
  const ConfigError e = errorOf([&] { u.finish(); });
  EXPECT_EQ(e.field(), "uav.v_max");
  EXPECT_NE(std::string(e.what()).find("sim.yaml"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
  EXPECT_NO_THROW(r.finish());  // the parent read "uav"
}

TEST(YamlReader, WrongTypeNamesTheFieldAndTheValue) {
  YamlReader r(YAML::Load("episode: {max_decisions: seventy}"), "sim.yaml");
  YamlReader e = r.child("episode");
  int t = 70;
  const ConfigError err = errorOf([&] { e.get("max_decisions", t); });
  EXPECT_EQ(err.field(), "episode.max_decisions");
  EXPECT_NE(std::string(err.what()).find("seventy"), std::string::npos) << err.what();
  EXPECT_EQ(t, 70);  // the default survives a failed read
}

TEST(YamlReader, RequiredKeyMissingFails) {
  YamlReader r(YAML::Load("x: 1"), "s.yaml");
  double y = 0;
  EXPECT_EQ(errorOf([&] { r.require("y", y); }).field(), "y");
  double x = 0;
  r.require("x", x);
  EXPECT_DOUBLE_EQ(x, 1.0);
}

TEST(YamlReader, ChildAndSequenceCheckTheirShapeAndIndexTheirPaths) {
  YamlReader r(YAML::Load("walls: [{count: 2}, {count: x}]\nuav: 3\nlist: {a: 1}"), "s.yaml");
  std::vector<YamlReader> walls = r.sequence("walls");
  ASSERT_EQ(walls.size(), 2u);
  int c = 0;
  walls[0].get("count", c);
  EXPECT_EQ(c, 2);
  EXPECT_EQ(errorOf([&] { walls[1].get("count", c); }).field(), "walls[1].count");
  EXPECT_EQ(errorOf([&] { r.child("uav"); }).field(), "uav");       // a scalar, not a mapping
  EXPECT_EQ(errorOf([&] { r.sequence("list"); }).field(), "list");  // a mapping, not a list
  EXPECT_TRUE(r.sequence("absent").empty());
  double v = 4.0;
  YamlReader none = r.child("absent");  // an absent child reads as empty: defaults stay
  none.get("v", v);
  EXPECT_DOUBLE_EQ(v, 4.0);
  EXPECT_NO_THROW(none.finish());
}

TEST(YamlReader, RootMustBeAMappingAndFilesAreNamed) {
  EXPECT_EQ(errorOf([] { YamlReader(YAML::Load("[1, 2]"), "s.yaml"); }).field(), "<root>");
  EXPECT_NO_THROW(YamlReader(YAML::Node(), "empty"));  // an empty file keeps every default
  const ConfigError missing = errorOf([] { loadYamlFile("/nonexistent/ufn.yaml"); });
  EXPECT_NE(std::string(missing.what()).find("/nonexistent/ufn.yaml"), std::string::npos);
  const std::string bad = testing::writeTemp("ufn_bad.yaml", "a: [1, 2\n");
  const ConfigError parse = errorOf([&] { loadYamlFile(bad); });
  EXPECT_NE(std::string(parse.what()).find("parse error"), std::string::npos) << parse.what();
}

}  // namespace
}  // namespace uav_fusion_nav
