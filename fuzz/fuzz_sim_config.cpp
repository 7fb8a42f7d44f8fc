// libFuzzer target: bytes as YAML text through parseSimConfig (the reader of config/sim.yaml and
// of the sim nodelet's parameters). Refusal with ConfigError or a YAML exception is fine; a crash,
// a sanitizer report or any other exception is a finding.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/simulator.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uav_fusion_nav;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const SimConfig c = parseSimConfig(YAML::Load(text), "fuzz");
    (void)c;
  } catch (const ConfigError&) {
  } catch (const YAML::Exception&) {
  }
  return 0;
}
