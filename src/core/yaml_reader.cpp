#include "uav_fusion_nav/core/yaml_reader.h"

#include <filesystem>
#include <ios>
#include <utility>

namespace uav_fusion_nav {

YamlReader::YamlReader(const YAML::Node& node, std::string source, std::string path)
    : node_(node), source_(std::move(source)), path_(std::move(path)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw ConfigError(path_.empty() ? "<root>" : path_, source_ + ": expected a mapping");
  }
}

YAML::Node YamlReader::lookup(const std::string& key) {
  seen_.insert(key);
  if (!node_ || node_.IsNull()) return YAML::Node();
  return node_[key];
}

YamlReader YamlReader::child(const std::string& key) {
  const YAML::Node n = lookup(key);
  if (n && !n.IsMap()) fail(key, "expected a mapping, got '" + YAML::Dump(n) + "'");
  return YamlReader(n ? n : YAML::Node(YAML::NodeType::Map), source_, fieldPath(key));
}

std::vector<YamlReader> YamlReader::sequence(const std::string& key) {
  const YAML::Node n = lookup(key);
  std::vector<YamlReader> out;
  if (!n) return out;
  if (!n.IsSequence()) fail(key, "expected a list, got '" + YAML::Dump(n) + "'");
  for (size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], source_, fieldPath(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

void YamlReader::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!seen_.count(key)) fail(key, "unknown key (misspelt?)");
  }
}

void YamlReader::fail(const std::string& key, const std::string& what) const {
  throw ConfigError(fieldPath(key), source_ + ": field '" + fieldPath(key) + "' " + what);
}

YAML::Node loadYamlFile(const std::string& path) {
  // A directory opens as a stream on Linux and then fails to read with std::ios_base::failure
  // (fuzz_scenario found it: a mixture component naming "" resolves to the scenario's folder).
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError("<file>", path + ": is a directory, not a YAML file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError("<file>", path + ": cannot open file");
  } catch (const YAML::Exception& e) {
    throw ConfigError("<file>", path + ": YAML parse error: " + e.what());
  } catch (const std::ios_base::failure& e) {
    throw ConfigError("<file>", path + ": cannot read file: " + e.what());
  }
}

}  // namespace uav_fusion_nav
