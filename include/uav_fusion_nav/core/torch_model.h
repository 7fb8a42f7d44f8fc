// TorchScript models exported by the trainer (uav-fusion-export) and their manifest: loading,
// validation at load time, and allocation-light inference at batch 1 with no autograd.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/depth_preprocessor.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/core/observation.h"

namespace uav_fusion_nav {

/// manifest.json of an exported model directory. Every field is checked on load; an error names
/// the manifest file and the field.
struct ModelManifest {
  std::string path;  //!< the manifest file
  std::string model_id, kind, algo, sensors;
  std::string actor_file;          //!< absolute path of the actor TorchScript
  std::string depth_encoder_file;  //!< absolute path of the depth CNN (empty for LiDAR-only)
  LidarDownsamplerConfig lidar;    //!< the bins the model was trained on
  int lidar_frames = 1;            //!< scans in its LiDAR input, oldest first (absent: 1)
  DepthPreprocessorConfig depth;   //!< the depth stack the model was trained on
  StateNormalization state;
  int feature_dim = 128;           //!< depth features
  double decision_period_s = 0.4;  //!< seconds per decision in training

  static ModelManifest load(const std::string& manifest_path);
  bool usesDepth() const { return !depth_encoder_file.empty(); }
  /// Floats of the actor's LiDAR input: lidar_frames x lidar.num_bins.
  int lidarSize() const { return lidar_frames * lidar.num_bins; }

  /// The manifest's "observation" and "action_scaling" sections (JSON text of one object with
  /// those two keys) for a model trained on these settings: what uav-fusion-export writes, from
  /// the run's own simulator config, and exactly what load() reads back. The LiDAR shape is
  /// [lidar_frames x num_bins] and observation.lidar_frames says how many scans that is.
  static std::string sectionsJson(const LidarDownsamplerConfig& lidar, int lidar_frames,
                                  const DepthPreprocessorConfig& depth,
                                  const StateNormalization& state, double decision_period_s);

  /// Where the vehicle these settings describe (the running simulator's or stack's sensors,
  /// limits and decision period) cannot give this model the observation it was trained on: one
  /// "field: model X, running Y" entry per difference (bins of a scan and their ranges, depth
  /// stack, state ranges, v_max, w_max, decision period), with the manifest's JSON pointer as the
  /// field; empty when they agree. The observation's memory (LiDAR frames, track lags) is the
  /// model's own and not compared: the decision nodelets build it from the manifest, and the
  /// in-process harness configures its simulator from the manifest (docs/design.md).
  std::vector<std::string> mismatches(const LidarDownsamplerConfig& lidar,
                                      const DepthPreprocessorConfig& depth,
                                      const StateNormalization& state,
                                      double decision_period_s) const;
};

struct TorchModelConfig {
  int num_threads = 1;   //!< intra-op threads of LibTorch and of OpenBLAS (process-wide)
  bool optimize = true;  //!< torch::jit::optimize_for_inference after loading
  /// Throws ConfigError naming the field (num_threads, unprefixed: the nodelets' ~num_threads).
  void validate() const;
};
/// Its count, once (the policy and depth_encoder nodelets' ~num_threads); optimize, a bool, is
/// beside it.
inline constexpr NumberField<TorchModelConfig, int> kTorchModelIntFields[] = {
    {"num_threads", &TorchModelConfig::num_threads, 1, 64, "1"},
};

/// A method of a TorchScript module besides forward: its name, input shapes (batch 1) and output.
struct TorchMethod {
  std::string name;
  std::vector<std::vector<int64_t>> input_shapes;
  std::vector<int64_t> output_shape;
};

/// One TorchScript module with fixed input shapes (batch 1) and one float32 output.
class TorchModel {
 public:
  /// Loads `file` and runs zeros of `input_shapes` through it; throws std::runtime_error naming
  /// the file if loading fails, the forward fails, or the output is not `output_shape`. Each
  /// method runs three times here: LibTorch optimises a graph on its second call, which would
  /// otherwise be a first decision's. `optional`: methods the module may have (a model exported
  /// before them has not): each one it has is kept through optimize_for_inference and checked like
  /// forward (callable with call()).
  TorchModel(const std::string& file, const std::vector<std::vector<int64_t>>& input_shapes,
             const std::vector<int64_t>& output_shape, const TorchModelConfig& config,
             const std::vector<TorchMethod>& optional = {});
  ~TorchModel();
  TorchModel(const TorchModel&) = delete;
  TorchModel& operator=(const TorchModel&) = delete;
  /// The process's inference threads: LibTorch's intra-op pool and, where LibTorch's BLAS is
  /// OpenBLAS, its pool too (which at::set_num_threads leaves at one thread per CPU). The
  /// constructor calls it with its config's num_threads.
  static void setNumThreads(int n);

  /// inputs[i] points at a contiguous float array of input_shapes[i]; writes the output.
  void forward(const std::vector<const float*>& inputs, float* output) const;
  /// Whether the module has optional method `i` (the constructor's `optional[i]`).
  bool has(size_t i) const;
  /// forward() for optional method `i`, which the module has (std::logic_error otherwise).
  void call(size_t i, const std::vector<const float*>& inputs, float* output) const;
  size_t outputSize() const;
  const std::string& file() const { return file_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string file_;
};

/// The deployed SAC-P policy: depth CNN (optional) + actor, as the manifest describes them.
class Policy {
 public:
  Policy(const ModelManifest& manifest, const TorchModelConfig& config);

  /// Depth stack (frames x H x W, normalised) -> features (feature_dim floats).
  void encodeDepth(const float* stack, float* features) const;
  /// Normalised lidar bins (manifest().lidarSize() floats: lidar_frames scans, oldest first), depth
  /// features (ignored by LiDAR-only models; may be null then) and normalised state ->
  /// deterministic action scaled to (v_max, w_max). Throws std::runtime_error if the model returns
  /// a non-finite action.
  VelocityCommand act(const float* lidar, const float* depth_features, const float* state) const;

  /// Whether act() can be run in two parts, encodeLidar() when the scan comes and
  /// actOnLidarFeatures() when the depth features do: a fusion model whose actor has its LiDAR
  /// branch as methods of its own (the trainer's ExportableActor since they were added, or
  /// `uav-fusion-export --upgrade`). The two give act()'s command bit for bit (the same graph,
  /// cut where the branch joins the others).
  bool splitsLidar() const { return splits_lidar_; }
  /// act()'s LiDAR branch: its input (as act()'s) -> feature_dim floats. Requires splitsLidar().
  void encodeLidar(const float* lidar, float* lidar_features) const;
  /// act() with its LiDAR branch's output given (encodeLidar()). Requires splitsLidar().
  VelocityCommand actOnLidarFeatures(const float* lidar_features, const float* depth_features,
                                     const float* state) const;

  const ModelManifest& manifest() const { return manifest_; }

 private:
  VelocityCommand toCommand(const float a[2]) const;
  ModelManifest manifest_;
  std::unique_ptr<TorchModel> encoder_, actor_;
  bool splits_lidar_ = false;
  std::vector<float> zeros_;  // stands in for an input the model does not use
};

}  // namespace uav_fusion_nav
