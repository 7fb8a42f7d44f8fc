// libFuzzer target: bytes as a scenario file through loadScenario (parse, validate). The input is
// written to fuzz.yaml in a scratch directory, so a mixture component may name fuzz.yaml itself
// (see fuzz/dict/yaml.dict). Refusal with ConfigError or a YAML exception is fine; a crash, a
// sanitizer report or any other exception is a finding.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uav_fusion_nav;
  const std::string path = fuzz::writeScratch("fuzz.yaml", data, size);
  try {
    const Scenario s = loadScenario(path);
    (void)s;
  } catch (const ConfigError&) {
  } catch (const YAML::Exception&) {
  }
  return 0;
}
