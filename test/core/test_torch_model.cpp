#include <ATen/Parallel.h>
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/torch_model.h"

namespace uav_fusion_nav {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string modelDir(const std::string& sensors) {
  return std::string(UFN_TEST_MODELS) + "/" + sensors;
}

json readJson(const std::string& path) {
  json j;
  std::ifstream(path) >> j;
  return j;
}

/// Copies a model directory and applies `edit` to its manifest.
std::string editedCopy(const std::string& name, const std::function<void(json&)>& edit) {
  const fs::path dst = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dst);
  fs::copy(modelDir("fusion"), dst, fs::copy_options::recursive);
  json m = readJson((dst / "manifest.json").string());
  edit(m);
  std::ofstream((dst / "manifest.json").string()) << m.dump(2);
  return (dst / "manifest.json").string();
}

TEST(TorchModel, ManifestCarriesTheTrainingObservationLayout) {
  const ModelManifest m = ModelManifest::load(modelDir("fusion") + "/manifest.json");
  EXPECT_EQ(m.sensors, "fusion");
  EXPECT_TRUE(m.usesDepth());
  const SimConfig sim = testing::noiselessConfig();  // what the models were exported against
  EXPECT_EQ(m.lidar.num_bins, sim.lidar_bins.num_bins);
  EXPECT_DOUBLE_EQ(m.lidar.max_range_m, sim.lidar_bins.max_range_m);
  EXPECT_DOUBLE_EQ(m.lidar.z_min_m, sim.lidar_bins.z_min_m);
  EXPECT_EQ(m.depth.frames, sim.depth.frames);
  EXPECT_DOUBLE_EQ(m.depth.max_range_m, sim.depth.max_range_m);
  EXPECT_DOUBLE_EQ(m.state.distance_max_m, sim.distance_max_m);
  EXPECT_DOUBLE_EQ(m.decision_period_s, sim.uav.decisionPeriod());
}

SimConfig unusualConfig() {  // every manifest field away from its default
  SimConfig c = testing::noiselessConfig();
  c.lidar_bins.num_bins = 96;
  c.lidar_bins.angle_min_rad = -3.0;
  c.lidar_bins.min_range_m = 0.2;
  c.lidar_bins.max_range_m = 12.5;
  c.lidar_bins.z_min_m = -0.4;
  c.lidar_bins.z_max_m = 0.6;
  c.depth.frames = 3;
  c.depth.out_height = 48;
  c.depth.out_width = 56;
  c.depth.max_range_m = 8.0;
  c.distance_max_m = 40.0;
  c.uav.v_max_mps = 1.5;
  c.uav.w_max_radps = 0.8;
  c.uav.steps_per_decision = 5;
  c.lidar_frames = 3;
  c.track_lags = {2, 5};
  c.guide.enabled = true;
  c.guide.resolution_m = 0.25;
  c.guide.clearance_m = 1.3;
  c.guide.preferred_clearance_m = 1.9;
  c.guide.clearance_weight = 4.0;
  c.guide.boundary_margin_m = 0.7;
  c.guide.lookahead_m = 1.7;
  return c;
}

TEST(TorchModel, WrittenSectionsAreWhatTheReaderReadsBack) {
  const SimConfig c = unusualConfig();
  const std::string path = editedCopy("sections", [&](json& m) {
    const json s = json::parse(ModelManifest::sectionsJson(
        c.lidar_bins, c.lidar_frames, c.depth, c.stateNormalization(), c.uav.decisionPeriod()));
    ASSERT_EQ(s.size(), 2u);  // observation and action_scaling, nothing else
    // the actor's LiDAR input: three scans of 96 bins
    ASSERT_EQ(s["observation"]["lidar"]["shape"], json::array({3 * 96}));
    ASSERT_EQ(s["observation"]["lidar_frames"], 3);
    m["observation"] = s["observation"];
    m["action_scaling"] = s["action_scaling"];
  });
  const ModelManifest m = ModelManifest::load(path);
  EXPECT_EQ(m.lidar.num_bins, 96);
  EXPECT_EQ(m.lidar_frames, 3);
  EXPECT_EQ(m.lidarSize(), 3 * 96);
  EXPECT_DOUBLE_EQ(m.lidar.angle_min_rad, -3.0);
  EXPECT_DOUBLE_EQ(m.lidar.min_range_m, 0.2);
  EXPECT_DOUBLE_EQ(m.lidar.max_range_m, 12.5);
  EXPECT_DOUBLE_EQ(m.lidar.z_min_m, -0.4);
  EXPECT_DOUBLE_EQ(m.lidar.z_max_m, 0.6);
  EXPECT_EQ(m.depth.frames, 3);
  EXPECT_EQ(m.depth.out_height, 48);
  EXPECT_EQ(m.depth.out_width, 56);
  EXPECT_DOUBLE_EQ(m.depth.max_range_m, 8.0);
  EXPECT_DOUBLE_EQ(m.state.distance_max_m, 40.0);
  EXPECT_DOUBLE_EQ(m.state.v_max_mps, 1.5);
  EXPECT_DOUBLE_EQ(m.state.w_max_radps, 0.8);
  EXPECT_EQ(m.state.track_lags, (std::vector<int>{2, 5}));
  EXPECT_DOUBLE_EQ(m.state.track_step_m, 1.5 * c.uav.decisionPeriod());
  EXPECT_EQ(m.state.size(), 9);
  EXPECT_TRUE(m.state.guide == c.guide);  // every field of the goal guide
  EXPECT_DOUBLE_EQ(m.decision_period_s, c.uav.decisionPeriod());
  // the model and the config it was written from agree; each setting changed is named
  EXPECT_TRUE(
      m.mismatches(c.lidar_bins, c.depth, c.stateNormalization(), c.uav.decisionPeriod()).empty());
  const SimConfig d = testing::noiselessConfig();
  const auto diff =
      m.mismatches(d.lidar_bins, d.depth, d.stateNormalization(), d.uav.decisionPeriod());
  EXPECT_EQ(diff.size(), 14u);
  auto named = [&](const std::string& pointer) {
    for (const auto& s : diff)
      if (s.rfind(pointer + ": model ", 0) == 0) return true;
    return false;
  };
  for (const char* p :
       {"/observation/lidar/shape/0 / lidar_frames", "/observation/lidar/max_range_m",
        "/observation/depth/shape/2", "/observation/state/distance_max_m",
        "/action_scaling/v_max_mps", "/observation/decision_period_s"}) {
    EXPECT_TRUE(named(p)) << p;
  }
}

/// The observation's memory (LiDAR frames, track lags, goal guide) is the model's own: a vehicle
/// config with other values is no mismatch (the decision nodelets build the memory from the
/// manifest); the bins of one scan still are.
TEST(TorchModel, ObservationMemoryIsTheModelsAndOldManifestsHaveNone) {
  SimConfig c = testing::noiselessConfig();
  const ModelManifest one = ModelManifest::load(modelDir("fusion") + "/manifest.json");
  EXPECT_EQ(one.lidar_frames, 1);
  EXPECT_TRUE(one.state.track_lags.empty());  // written before the track memory
  EXPECT_FALSE(one.state.guide.enabled);      // and before the goal guide
  EXPECT_EQ(one.state.size(), kMotionStateSize);
  c.lidar_frames = 3;
  c.track_lags = {4, 16};
  c.guide.enabled = true;
  EXPECT_TRUE(one.mismatches(c.lidar_bins, c.depth, c.stateNormalization(), c.uav.decisionPeriod())
                  .empty());
  c.lidar_bins.num_bins = 64;
  const auto diff =
      one.mismatches(c.lidar_bins, c.depth, c.stateNormalization(), c.uav.decisionPeriod());
  ASSERT_EQ(diff.size(), 1u);
  EXPECT_EQ(diff[0], "/observation/lidar/shape/0 / lidar_frames: model 128, running 64");
  // A manifest written before the LiDAR history (no lidar_frames) is a one-scan model.
  const ModelManifest old = ModelManifest::load(
      editedCopy("no_frames", [](json& m) { m["observation"].erase("lidar_frames"); }));
  EXPECT_EQ(old.lidar_frames, 1);
  EXPECT_EQ(old.lidar.num_bins, 128);
  // a state shape that disagrees with the lags is named
  const std::string path = editedCopy("bad_track", [](json& m) {
    m["observation"]["state"]["track_lags"] = json::array({2, 4});
    m["observation"]["state"]["track_step_m"] = 0.4;
  });
  try {
    ModelManifest::load(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "/observation/state/shape") << e.what();
  }
  // an invalid or incomplete goal guide is named
  const std::string bad_guide = editedCopy("bad_guide", [&](json& m) {
    m["observation"] = json::parse(ModelManifest::sectionsJson(
        c.lidar_bins, 1, c.depth, StateNormalization{}, 0.4))["observation"];
    m["observation"]["state"]["guide"]["lookahead_m"] = 0.0;
  });
  try {
    ModelManifest::load(bad_guide);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "observation.guide.lookahead_m") << e.what();
  }
  const std::string no_field = editedCopy("guide_field", [&](json& m) {
    m["observation"]["state"]["guide"] = json{{"enabled", true}};
  });
  try {
    ModelManifest::load(no_field);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "/observation/state/guide/resolution_m") << e.what();
  }
}

TEST(TorchModel, InvalidLidarFramesInAManifestAreNamed) {
  for (const json& bad : {json(0), json(17), json("three")}) {
    const std::string path =
        editedCopy("bad_frames", [&](json& m) { m["observation"]["lidar_frames"] = bad; });
    try {
      ModelManifest::load(path);
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "/observation/lidar_frames") << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  // 128 values are not 3 scans of whole bins
  const std::string path =
      editedCopy("bad_split", [](json& m) { m["observation"]["lidar_frames"] = 3; });
  try {
    ModelManifest::load(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "/observation/lidar/shape") << e.what();
  }
}

/// LibTorch reproduces the Python actor and encoder on the same inputs (the export contract);
/// lidar_history is a fusion model on three LiDAR frames ([1, 384]).
TEST(TorchModel, LibTorchReproducesPythonOnReferenceInputs) {
  for (const std::string sensors : {"fusion", "lidar", "lidar_history"}) {
    const ModelManifest m = ModelManifest::load(modelDir(sensors) + "/manifest.json");
    Policy policy(m, {});
    const json ref = readJson(modelDir(sensors) + "/reference.json");
    const auto lidar = ref["lidar"].get<std::vector<float>>();
    const auto depth = ref["depth"].get<std::vector<float>>();
    const auto feats_ref = ref["depth_features"].get<std::vector<float>>();
    const auto state = ref["state"].get<std::vector<float>>();
    const auto action = ref["action"].get<std::vector<float>>();
    std::vector<float> feats(128);
    if (m.usesDepth()) {
      policy.encodeDepth(depth.data(), feats.data());
      for (int i = 0; i < 128; ++i)
        ASSERT_NEAR(feats[i], feats_ref[i], 1e-4) << sensors << " " << i;
    } else {
      EXPECT_THROW(policy.encodeDepth(depth.data(), feats.data()), std::logic_error);
    }
    const VelocityCommand c = policy.act(lidar.data(), feats_ref.data(), state.data());
    EXPECT_NEAR(c.v_mps, action[0] * m.state.v_max_mps, 1e-5) << sensors;
    EXPECT_NEAR(c.w_radps, action[1] * m.state.w_max_radps, 1e-5) << sensors;
  }
}

/// num_threads reaches OpenBLAS's pool too (Debian's LibTorch does its matmuls there), which
/// at::set_num_threads alone leaves at one thread per CPU.
TEST(TorchModel, NumThreadsCapsOpenBlasToo) {
  using GetThreads = int (*)();
  auto* get = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  if (get == nullptr) GTEST_SKIP() << "LibTorch's BLAS here is not OpenBLAS";
  TorchModel::setNumThreads(2);
  EXPECT_EQ(get(), 2);
  const ModelManifest m = ModelManifest::load(modelDir("fusion") + "/manifest.json");
  Policy policy(m, {});  // num_threads 1, the default
  EXPECT_EQ(get(), 1);
  EXPECT_EQ(at::get_num_threads(), 1);
}

TEST(TorchModel, MissingFilesAndFieldsAreNamed) {
  try {
    ModelManifest::load("/nonexistent/manifest.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/manifest.json"), std::string::npos);
  }
  const std::string no_field =
      editedCopy("no_field", [](json& m) { m["observation"]["lidar"].erase("max_range_m"); });
  try {
    ModelManifest::load(no_field);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "/observation/lidar/max_range_m");
    EXPECT_NE(std::string(e.what()).find(no_field), std::string::npos);
  }
  const std::string no_file =
      editedCopy("no_file", [](json& m) { m["files"]["actor"] = "gone.pt"; });
  try {
    ModelManifest::load(no_file);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "/files/actor");
    EXPECT_NE(std::string(e.what()).find("gone.pt"), std::string::npos);
  }
  EXPECT_THROW(
      ModelManifest::load(editedCopy("bad_version", [](json& m) { m["manifest_version"] = 9; })),
      ConfigError);
  // Regression (fuzz_manifest): a shape shorter than the reader indexes threw std::out_of_range,
  // naming neither the file nor the field.
  for (const auto& edit : std::vector<std::pair<std::string, json>>{
           {"/observation/lidar/shape", json::array()},
           {"/outputs/depth_encoder/shape", json::array({-1})}}) {
    const std::string& pointer = edit.first;
    const std::string short_shape =
        editedCopy("short_shape", [&](json& m) { m[json::json_pointer(pointer)] = edit.second; });
    try {
      ModelManifest::load(short_shape);
      FAIL() << pointer;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), pointer);
      EXPECT_NE(std::string(e.what()).find(short_shape), std::string::npos) << e.what();
    }
  }
}

TEST(TorchModel, ShapeMismatchBetweenManifestAndModelIsAClearError) {
  // The manifest claims 64 LiDAR bins; the actor takes 128.
  const ModelManifest m = ModelManifest::load(
      editedCopy("bad_shape", [](json& j) { j["observation"]["lidar"]["shape"] = {64}; }));
  try {
    Policy p(m, {});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("actor.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[1, 64]"), std::string::npos) << e.what();
  }
  // A file that is not TorchScript.
  const fs::path junk = fs::path(::testing::TempDir()) / "junk.pt";
  std::ofstream(junk.string()) << "not a model";
  EXPECT_THROW(TorchModel(junk.string(), {{1, 5}}, {1, 2}, {}), std::runtime_error);
}

}  // namespace
}  // namespace uav_fusion_nav
