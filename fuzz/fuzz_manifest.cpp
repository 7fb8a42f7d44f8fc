// libFuzzer target: bytes as a model manifest.json through ModelManifest::load. The input is
// written to manifest.json in a scratch directory that also holds actor.pt and depth_encoder.pt
// (empty: the reader only checks that the named files exist; loading TorchScript is not fuzzed).
// Refusal with ConfigError is fine (the reader wraps JSON errors into it); a crash, a sanitizer
// report or any other exception is a finding.
#include <cstddef>
#include <cstdint>
#include <fstream>

#include "fuzz_common.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/torch_model.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const char* f : {"actor.pt", "depth_encoder.pt"}) {
    std::ofstream(uav_fusion_nav::fuzz::scratchDir() / f);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uav_fusion_nav;
  const std::string path = fuzz::writeScratch("manifest.json", data, size);
  try {
    const ModelManifest m = ModelManifest::load(path);
    (void)m;
  } catch (const ConfigError&) {
  }
  return 0;
}
