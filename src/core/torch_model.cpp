#include "uav_fusion_nav/core/torch_model.h"

#include <ATen/Parallel.h>
#include <dlfcn.h>
#include <torch/script.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {

namespace {

using nlohmann::json;

template <typename T>
struct IsIntegerVector : std::false_type {};
template <typename I>
struct IsIntegerVector<std::vector<I>> : std::is_integral<I> {};

/// `v` as the integer type I: a JSON integer within I's range, else a ConfigError naming the
/// field. nlohmann's get<int>() converts any number, and a float outside int's range is undefined
/// behaviour (fuzz_manifest: a shape element of 6.4e79).
template <typename I>
I integerValue(const json& v, const std::string& pointer, const std::string& file) {
  const bool fits =
      v.is_number_unsigned()
          ? v.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<I>::max())
          : v.is_number_integer() && v.get<int64_t>() >= std::numeric_limits<I>::min() &&
                v.get<int64_t>() <= static_cast<int64_t>(std::numeric_limits<I>::max());
  if (!fits) {
    throw ConfigError(pointer, file + ": manifest field '" + pointer +
                                   "' is missing or invalid (not an integer in range: " + v.dump() +
                                   ")");
  }
  return static_cast<I>(v.is_number_unsigned() ? static_cast<int64_t>(v.get<uint64_t>())
                                               : v.get<int64_t>());
}

/// Reads a required field at a JSON pointer, naming the manifest and the field on error; integers
/// (and arrays of them) must be JSON integers within the target type's range.
template <typename T>
T field(const json& j, const std::string& pointer, const std::string& file) {
  try {
    const json& v = j.at(json::json_pointer(pointer));
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      return integerValue<T>(v, pointer, file);
    } else if constexpr (IsIntegerVector<T>::value) {
      if (!v.is_array()) return v.get<T>();  // throws json's type_error, reported below
      T out;
      out.reserve(v.size());
      for (const json& e : v) out.push_back(integerValue<typename T::value_type>(e, pointer, file));
      return out;
    } else {
      return v.get<T>();
    }
  } catch (const json::exception& e) {
    throw ConfigError(pointer, file + ": manifest field '" + pointer + "' is missing or invalid (" +
                                   e.what() + ")");
  }
}

/// The manifest's observation.state.guide section: every field of the table, and what it means.
json guideJson(const GoalGuideConfig& g) {
  json j = {{"enabled", g.enabled}};
  for (const auto& [key, value] : fieldValues(kGoalGuideFields, g)) j[key] = value;
  j["value"] =
      "enabled: d is the length of the path planned on the LiDAR returns seen so far in the "
      "episode and theta_diff the bearing of the point lookahead_m along it; disabled: the "
      "straight line to the goal";
  return j;
}

/// Element `i` of the shape at `pointer` (a required array of integers), naming the field when the
/// array is shorter (fuzz_manifest: a bare std::out_of_range named neither file nor field).
template <typename T>
T shapeAt(const json& j, const std::string& pointer, size_t i, const std::string& file) {
  const auto shape = field<std::vector<T>>(j, pointer, file);
  if (shape.size() <= i) {
    throw ConfigError(pointer, file + ": manifest field '" + pointer + "' has " +
                                   std::to_string(shape.size()) +
                                   " element(s); expected at least " + std::to_string(i + 1));
  }
  return shape[i];
}

std::string shapeString(const std::vector<int64_t>& s) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < s.size(); ++i) o << (i ? ", " : "") << s[i];
  o << "]";
  return o.str();
}

}  // namespace

ModelManifest ModelManifest::load(const std::string& manifest_path) {
  std::ifstream in(manifest_path);
  if (!in) throw ConfigError("<file>", manifest_path + ": cannot open the model manifest");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw ConfigError("<file>", manifest_path + ": not valid JSON: " + e.what());
  }
  const std::string& f = manifest_path;
  const int version = field<int>(j, "/manifest_version", f);
  if (version != 1) {
    throw ConfigError("/manifest_version", f + ": manifest_version " + std::to_string(version) +
                                               " is not supported (this build reads 1)");
  }
  ModelManifest m;
  m.path = manifest_path;
  m.model_id = field<std::string>(j, "/model_id", f);
  m.kind = field<std::string>(j, "/kind", f);
  m.algo = field<std::string>(j, "/algo", f);
  m.sensors = field<std::string>(j, "/sensors", f);
  if (m.sensors != "fusion" && m.sensors != "depth" && m.sensors != "lidar") {
    throw ConfigError("/sensors",
                      f + ": sensors '" + m.sensors + "' is not fusion, depth or lidar");
  }
  const std::filesystem::path dir = std::filesystem::path(manifest_path).parent_path();
  auto resolve = [&](const std::string& pointer) {
    const std::filesystem::path p = dir / field<std::string>(j, pointer, f);
    if (!std::filesystem::exists(p)) {
      throw ConfigError(
          pointer, f + ": file '" + p.string() + "' named by '" + pointer + "' does not exist");
    }
    return p.string();
  };
  m.actor_file = resolve("/files/actor");
  if (m.sensors != "lidar") m.depth_encoder_file = resolve("/files/depth_encoder");

  // Manifests from before the LiDAR history have no lidar_frames: one scan.
  if (j.contains("observation") && j["observation"].is_object() &&
      j["observation"].contains("lidar_frames")) {
    m.lidar_frames = field<int>(j, "/observation/lidar_frames", f);
    try {
      validateLidarFrames("/observation/lidar_frames", m.lidar_frames);
    } catch (const ConfigError& e) {
      throw ConfigError(e.field(), f + ": " + e.reason());
    }
  }
  const int lidar_size = shapeAt<int>(j, "/observation/lidar/shape", 0, f);
  if (lidar_size % m.lidar_frames != 0) {
    throw ConfigError("/observation/lidar/shape",
                      f + ": " + std::to_string(lidar_size) + " values are not " +
                          std::to_string(m.lidar_frames) + " scans (/observation/lidar_frames)");
  }
  m.lidar.num_bins = lidar_size / m.lidar_frames;
  m.lidar.angle_min_rad = field<double>(j, "/observation/lidar/angle_min_rad", f);
  m.lidar.min_range_m = field<double>(j, "/observation/lidar/min_range_m", f);
  m.lidar.max_range_m = field<double>(j, "/observation/lidar/max_range_m", f);
  m.lidar.z_min_m = field<double>(j, "/observation/lidar/z_min_m", f);
  m.lidar.z_max_m = field<double>(j, "/observation/lidar/z_max_m", f);
  const auto ds = field<std::vector<int>>(j, "/observation/depth/shape", f);
  if (ds.size() != 3)
    throw ConfigError("/observation/depth/shape", f + ": expected [frames, H, W]");
  m.depth.frames = ds[0];
  m.depth.out_height = ds[1];
  m.depth.out_width = ds[2];
  m.depth.max_range_m = field<double>(j, "/observation/depth/max_range_m", f);
  m.state.distance_max_m = field<double>(j, "/observation/state/distance_max_m", f);
  m.state.v_max_mps = field<double>(j, "/action_scaling/v_max_mps", f);
  m.state.w_max_radps = field<double>(j, "/action_scaling/w_max_radps", f);
  // Manifests from before the track memory have no track_lags: the 5-vector.
  if (j.contains(json::json_pointer("/observation/state/track_lags"))) {
    m.state.track_lags = field<std::vector<int>>(j, "/observation/state/track_lags", f);
    m.state.track_step_m = field<double>(j, "/observation/state/track_step_m", f);
  }
  // Manifests from before the goal guide have none: the straight line.
  if (j.contains(json::json_pointer("/observation/state/guide"))) {
    GoalGuideConfig& g = m.state.guide;
    g.enabled = field<bool>(j, "/observation/state/guide/enabled", f);
    for (const NumberField<GoalGuideConfig>& gf : kGoalGuideFields) {
      g.*gf.member = field<double>(j, std::string("/observation/state/guide/") + gf.key, f);
    }
  }
  const int state_size = shapeAt<int>(j, "/observation/state/shape", 0, f);
  if (state_size != m.state.size()) {
    throw ConfigError("/observation/state/shape",
                      f + ": " + std::to_string(state_size) + " values, but 5 + 2 x " +
                          std::to_string(m.state.track_lags.size()) + " track lags make " +
                          std::to_string(m.state.size()));
  }
  m.decision_period_s = field<double>(j, "/observation/decision_period_s", f);
  m.feature_dim = static_cast<int>(shapeAt<int64_t>(j, "/outputs/depth_encoder/shape", 1, f));
  validateFrom(m.lidar, f);
  validateFrom(m.depth, f);
  validateFrom(m.state, f);
  return m;
}

std::string ModelManifest::sectionsJson(const LidarDownsamplerConfig& lidar, int lidar_frames,
                                        const DepthPreprocessorConfig& depth,
                                        const StateNormalization& state, double decision_period_s) {
  validateLidarFrames("observation.lidar_frames", lidar_frames);
  state.validate();
  std::vector<std::string> layout = {"d", "sin(theta_diff)", "cos(theta_diff)", "v", "w"};
  for (const int k : state.track_lags) {
    layout.push_back("track_" + std::to_string(k) + "_forward");
    layout.push_back("track_" + std::to_string(k) + "_left");
  }
  const json j = {
      {"observation",
       {{"lidar",
         {{"shape", {lidar_frames * lidar.num_bins}},
          {"frame", "base_link"},
          {"angle_min_rad", lidar.angle_min_rad},
          {"min_range_m", lidar.min_range_m},
          {"max_range_m", lidar.max_range_m},
          {"z_min_m", lidar.z_min_m},
          {"z_max_m", lidar.z_max_m},
          {"value",
           "min horizontal range per bin / max_range_m; empty bin = 1; lidar_frames scans of "
           "num_bins, oldest first, one per decision"}}},
        {"lidar_frames", lidar_frames},
        {"depth",
         {{"shape", {depth.frames, depth.out_height, depth.out_width}},
          {"max_range_m", depth.max_range_m},
          {"value", "depth / max_range_m; invalid (0, NaN, Inf, > max) = 1; oldest frame first"}}},
        {"state",
         {{"shape", {state.size()}},
          {"layout", layout},
          {"distance_max_m", state.distance_max_m},
          {"v_max_mps", state.v_max_mps},
          {"w_max_radps", state.w_max_radps},
          {"track_lags", state.track_lags},
          {"track_step_m", state.track_step_m},
          {"guide", guideJson(state.guide)},
          {"value",
           "d/distance_max; (sin+1)/2; (cos+1)/2; (v/v_max+1)/2; (w/w_max+1)/2; per track lag k "
           "the position k decisions ago in the body frame (forward, left) as "
           "(x/(k track_step_m)+1)/2, clamped to [0, 1]"}}},
        {"decision_period_s", decision_period_s}}},
      {"action_scaling", {{"v_max_mps", state.v_max_mps}, {"w_max_radps", state.w_max_radps}}}};
  return j.dump();
}

std::vector<std::string> ModelManifest::mismatches(const LidarDownsamplerConfig& l,
                                                   const DepthPreprocessorConfig& d,
                                                   const StateNormalization& s,
                                                   double decision_period_s) const {
  std::vector<std::string> out;
  auto check = [&](const char* pointer, double model, double running) {
    if (std::abs(model - running) > 1e-9 * std::max(1.0, std::abs(running))) {
      std::ostringstream o;
      o << pointer << ": model " << model << ", running " << running;
      out.push_back(o.str());
    }
  };
  // per scan: the manifest's LiDAR shape is lidar_frames x bins
  check("/observation/lidar/shape/0 / lidar_frames", lidar.num_bins, l.num_bins);
  check("/observation/lidar/angle_min_rad", lidar.angle_min_rad, l.angle_min_rad);
  check("/observation/lidar/min_range_m", lidar.min_range_m, l.min_range_m);
  check("/observation/lidar/max_range_m", lidar.max_range_m, l.max_range_m);
  check("/observation/lidar/z_min_m", lidar.z_min_m, l.z_min_m);
  check("/observation/lidar/z_max_m", lidar.z_max_m, l.z_max_m);
  if (usesDepth()) {
    check("/observation/depth/shape/0", depth.frames, d.frames);
    check("/observation/depth/shape/1", depth.out_height, d.out_height);
    check("/observation/depth/shape/2", depth.out_width, d.out_width);
    check("/observation/depth/max_range_m", depth.max_range_m, d.max_range_m);
  }
  check("/observation/state/distance_max_m", state.distance_max_m, s.distance_max_m);
  check("/action_scaling/v_max_mps", state.v_max_mps, s.v_max_mps);
  check("/action_scaling/w_max_radps", state.w_max_radps, s.w_max_radps);
  check("/observation/decision_period_s", this->decision_period_s, decision_period_s);
  return out;
}

namespace {
// One method of a loaded module, with the shapes its inputs are wrapped in (batch 1).
struct BoundMethod {
  std::string name;
  std::vector<std::vector<int64_t>> input_shapes;
  size_t output_size = 0;

  void run(torch::jit::script::Module& module, const std::vector<const float*>& inputs,
           float* output) const {
    torch::NoGradGuard no_grad;
    std::vector<torch::jit::IValue> in;
    in.reserve(inputs.size());
    for (size_t i = 0; i < inputs.size(); ++i) {
      in.emplace_back(torch::from_blob(const_cast<float*>(inputs[i]), input_shapes[i]));
    }
    const torch::Tensor out = module.get_method(name)(std::move(in)).toTensor().contiguous();
    std::memcpy(output, out.data_ptr<float>(), output_size * sizeof(float));
  }
};
}  // namespace

struct TorchModel::Impl {
  mutable torch::jit::script::Module module;
  BoundMethod forward;
  std::vector<std::optional<BoundMethod>> optional;
};

void TorchModelConfig::validate() const { validateFields(kTorchModelIntFields, *this, ""); }

void TorchModel::setNumThreads(int n) {
  at::set_num_threads(n);
  // LibTorch's matmuls go to the system BLAS (Debian: OpenBLAS's pthread build, picked at run
  // time), whose own pool (one thread per CPU) at::set_num_threads does not reach: cap it too,
  // so that num_threads = 1 is one thread. Looked up, not linked: another BLAS has no such call.
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    f(n);
  }
}

namespace {
// Runs zeros of `m`'s input shapes through it: throws naming the file and the method unless it
// takes them and returns `output_shape`; returns the bound method. Then runs them again: LibTorch's
// profiling executor profiles a graph's first call and compiles its optimised plan on the next,
// which would otherwise be the first decisions' (a 5-10 ms stall each in the first episode).
constexpr int kWarmupCalls = 3;
BoundMethod checkMethod(torch::jit::script::Module& module, const std::string& file,
                        const TorchMethod& m) {
  std::vector<std::vector<float>> zeros;
  std::vector<torch::jit::IValue> in;
  for (const auto& s : m.input_shapes) {
    size_t n = 1;
    for (int64_t d : s) n *= static_cast<size_t>(d);
    zeros.emplace_back(n, 0.f);
    in.emplace_back(torch::from_blob(zeros.back().data(), s));
  }
  const std::string what = m.name == "forward" ? "the model" : "the model's " + m.name + "()";
  torch::NoGradGuard no_grad;
  torch::Tensor out;
  try {
    out = module.get_method(m.name)(std::move(in)).toTensor();
  } catch (const std::exception& e) {
    std::string shapes;
    for (const auto& s : m.input_shapes) shapes += shapeString(s) + " ";
    throw std::runtime_error(file + ": " + what + " does not accept inputs of shapes " + shapes +
                             "(as the manifest describes them): " + e.what());
  }
  if (out.sizes().vec() != m.output_shape) {
    throw std::runtime_error(file + ": " + what + "'s output has shape " +
                             shapeString(out.sizes().vec()) + ", the manifest says " +
                             shapeString(m.output_shape));
  }
  BoundMethod bound{m.name, m.input_shapes, static_cast<size_t>(out.numel())};
  std::vector<float> sink(bound.output_size);
  std::vector<const float*> ptrs;
  for (const auto& z : zeros) ptrs.push_back(z.data());
  for (int i = 1; i < kWarmupCalls; ++i) bound.run(module, ptrs, sink.data());
  return bound;
}
}  // namespace

TorchModel::TorchModel(const std::string& file,
                       const std::vector<std::vector<int64_t>>& input_shapes,
                       const std::vector<int64_t>& output_shape, const TorchModelConfig& config,
                       const std::vector<TorchMethod>& optional)
    : impl_(std::make_unique<Impl>()), file_(file) {
  config.validate();
  setNumThreads(config.num_threads);
  try {
    impl_->module = torch::jit::load(file);
  } catch (const c10::Error& e) {
    throw std::runtime_error(file +
                             ": cannot load TorchScript model: " + e.what_without_backtrace());
  }
  impl_->module.eval();
  std::vector<std::string> present;
  for (const auto& m : optional) {
    if (impl_->module.find_method(m.name)) present.push_back(m.name);
  }
  if (config.optimize) {
    try {
      impl_->module = torch::jit::optimize_for_inference(impl_->module, present);
    } catch (const c10::Error&) {
      // Not frozen or not optimisable: run it as saved.
    }
  }
  impl_->forward = checkMethod(impl_->module, file, {"forward", input_shapes, output_shape});
  for (const auto& m : optional) {
    impl_->optional.emplace_back();
    if (std::find(present.begin(), present.end(), m.name) != present.end()) {
      impl_->optional.back() = checkMethod(impl_->module, file, m);
    }
  }
}

TorchModel::~TorchModel() = default;

void TorchModel::forward(const std::vector<const float*>& inputs, float* output) const {
  impl_->forward.run(impl_->module, inputs, output);
}

bool TorchModel::has(size_t i) const {
  return i < impl_->optional.size() && impl_->optional[i].has_value();
}

void TorchModel::call(size_t i, const std::vector<const float*>& inputs, float* output) const {
  if (!has(i))
    throw std::logic_error(file_ + ": TorchModel::call: no optional method " + std::to_string(i));
  impl_->optional[i]->run(impl_->module, inputs, output);
}

size_t TorchModel::outputSize() const { return impl_->forward.output_size; }

Policy::Policy(const ModelManifest& manifest, const TorchModelConfig& config)
    : manifest_(manifest) {
  const int64_t f = manifest_.feature_dim, l = manifest_.lidarSize();
  if (manifest_.usesDepth()) {
    encoder_ = std::make_unique<TorchModel>(
        manifest_.depth_encoder_file,
        std::vector<std::vector<int64_t>>{
            {1, manifest_.depth.frames, manifest_.depth.out_height, manifest_.depth.out_width}},
        std::vector<int64_t>{1, f}, config);
  }
  // A fusion actor's LiDAR branch as methods of its own: the decision runs it ahead of the
  // depth features (splitsLidar()). Other actors need no split: one input is all they wait for.
  std::vector<TorchMethod> split;
  if (manifest_.usesDepth() && manifest_.sensors != "depth") {
    split = {{"lidar_features", {{1, l}}, {1, f}},
             {"act_on_lidar_features", {{1, f}, {1, f}, {1, manifest_.state.size()}}, {1, 2}}};
  }
  actor_ = std::make_unique<TorchModel>(
      manifest_.actor_file,
      std::vector<std::vector<int64_t>>{{1, l}, {1, f}, {1, manifest_.state.size()}},
      std::vector<int64_t>{1, 2}, config, split);
  splits_lidar_ = actor_->has(0) && actor_->has(1);
  zeros_.assign(static_cast<size_t>(std::max(f, l)), 0.f);
}

void Policy::encodeDepth(const float* stack, float* features) const {
  if (!encoder_)
    throw std::logic_error("Policy::encodeDepth: model '" + manifest_.model_id + "' uses no depth");
  encoder_->forward({stack}, features);
}

VelocityCommand Policy::act(const float* lidar, const float* depth_features,
                            const float* state) const {
  float a[2];
  actor_->forward({manifest_.sensors == "depth" ? zeros_.data() : lidar,
                   manifest_.sensors == "lidar" ? zeros_.data() : depth_features, state},
                  a);
  return toCommand(a);
}

void Policy::encodeLidar(const float* lidar, float* lidar_features) const {
  if (!splits_lidar_) {
    throw std::logic_error("Policy::encodeLidar: model '" + manifest_.model_id +
                           "' has no separate LiDAR branch");
  }
  actor_->call(0, {lidar}, lidar_features);
}

VelocityCommand Policy::actOnLidarFeatures(const float* lidar_features, const float* depth_features,
                                           const float* state) const {
  if (!splits_lidar_) {
    throw std::logic_error("Policy::actOnLidarFeatures: model '" + manifest_.model_id +
                           "' has no separate LiDAR branch");
  }
  float a[2];
  actor_->call(1, {lidar_features, depth_features, state}, a);
  return toCommand(a);
}

VelocityCommand Policy::toCommand(const float a[2]) const {
  if (!std::isfinite(a[0]) || !std::isfinite(a[1])) {
    throw std::runtime_error("policy '" + manifest_.model_id + "' returned a non-finite action");
  }
  return actionToCommand(manifest_.state, a[0], a[1]);
}

}  // namespace uav_fusion_nav
