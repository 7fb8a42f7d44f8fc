// Strict YAML reading for Config structs and scenario files: every error names the source (file),
// the field path and the offending value; unknown keys are errors, so a typo never passes silently.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

class YamlReader {
 public:
  /// `source` names where the node came from (a file path, or "ROS parameters").
  YamlReader(const YAML::Node& node, std::string source, std::string path = "");

  /// Reads `key` into `value` if present (keeps the default otherwise).
  template <typename T>
  void get(const std::string& key, T& value) {
    const YAML::Node n = lookup(key);
    if (!n) return;
    try {
      value = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, "cannot read value '" + YAML::Dump(n) + "' as the expected type");
    }
  }
  /// Reads a required key.
  template <typename T>
  void require(const std::string& key, T& value) {
    if (!has(key)) fail(key, "is required");
    get(key, value);
  }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  /// Sub-reader for a mapping under `key` (an empty mapping if absent).
  YamlReader child(const std::string& key);
  /// Sub-readers for the elements of a sequence under `key`.
  std::vector<YamlReader> sequence(const std::string& key);
  /// Throws if the mapping has keys that were never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  std::string fieldPath(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const std::string& source() const { return source_; }
  const YAML::Node& node() const { return node_; }

 private:
  YAML::Node lookup(const std::string& key);
  YAML::Node node_;
  std::string source_, path_;
  std::set<std::string> seen_;
};

/// Loads a YAML file; a missing or unparsable file throws ConfigError naming it.
YAML::Node loadYamlFile(const std::string& path);

/// Rethrows a ConfigError from validate() with the source prepended, keeping the field.
template <typename Config>
void validateFrom(const Config& config, const std::string& source) {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(e.field(), source + ": " + e.reason());
  }
}

}  // namespace uav_fusion_nav
