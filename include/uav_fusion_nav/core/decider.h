// The one decision interface: every decision maker of the stack, the learned policy and the
// classical planners (APF, DWA), is a Decider that maps the observation ObservationBuilder writes
// (normalised LiDAR scans, depth stack or its features, state vector) to a velocity command in
// m/s and rad/s. makeDecider builds one by kind; the decision nodelets, the evaluation harness
// (through the Python bindings) and the benchmarks all call it. The feasibility oracle is not a
// Decider: it reads the episode's true layout, not the observation (oracle_planner.h).
#pragma once

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/goal_guide.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/core/observation.h"
#include "uav_fusion_nav/core/planner.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/core/torch_model.h"

namespace uav_fusion_nav {

/// One decision's observation: views of the arrays ObservationBuilder::write fills (the
/// simulator's and the env's observation), each normalised to [0, 1].
struct Observation {
  const float* lidar = nullptr;  //!< lidar_frames x num_bins, oldest scan first
  const float* state = nullptr;  //!< [d, sin, cos, v, w] and the track memory (StateVector)
  /// Depth features (feature_dim floats, the depth CNN's output, as the depth_encoder nodelet
  /// publishes them); null: the decider encodes `depth` itself.
  const float* depth_features = nullptr;
  const float* depth = nullptr;  //!< depth stack (frames x H x W); read only without features
};

/// What a decider reads and how its command scales: the contract a caller sizes its inputs by.
struct DeciderInfo {
  std::string kind;      //!< "policy", "apf" or "dwa"
  std::string label;     //!< for statistics: the model's algorithm (e.g. "sacp") or the kind
  std::string model_id;  //!< the model's id (empty for a planner)
  LidarDownsamplerConfig lidar;    //!< the bins of one scan (layout and normalisation)
  int lidar_frames = 1;            //!< scans in Observation::lidar
  DepthPreprocessorConfig depth;   //!< the depth stack, when uses_depth
  StateNormalization state;        //!< the state's layout and ranges; v_max, w_max scale the action
  bool uses_lidar = true;          //!< reads Observation::lidar
  bool uses_depth = false;         //!< reads depth features (or the stack)
  int feature_dim = 0;             //!< depth features, when uses_depth
  double decision_period_s = 0.4;  //!< seconds per decision it was trained or tuned at
  int lidarSize() const { return lidar_frames * lidar.num_bins; }
  size_t depthSize() const {
    return static_cast<size_t>(depth.frames) * depth.out_height * depth.out_width;
  }
};

class Decider {
 public:
  virtual ~Decider() = default;
  /// One decision: a command within the limits (info().state's v_max, w_max), always finite.
  /// Throws std::invalid_argument for a missing input it needs and std::runtime_error if the
  /// decision failed (a non-finite model output).
  virtual VelocityCommand decide(const Observation& obs) = 0;
  /// The LiDAR-only part of the next decide(), done ahead of it: `lidar` is the LiDAR input
  /// (info().lidarSize() floats) that decide()'s observation will bring. The decision nodelet
  /// calls it when the scan has come and the depth features are still on their way. decide()
  /// then reuses the work if its observation's LiDAR input equals `lidar`, with the command it
  /// would have made anyway. Returns whether there was such work (the default: none).
  virtual bool prepareLidar(const float* /*lidar*/) { return false; }
  /// Whether the last decide() reused the work of prepareLidar().
  virtual bool usedPreparedLidar() const { return false; }
  const DeciderInfo& info() const { return info_; }
  /// A line for logs: what decides, on which inputs.
  virtual std::string describe() const = 0;

 protected:
  DeciderInfo info_;
};

/// The exported SAC-P policy (depth CNN + actor, core::Policy) on the observation.
class PolicyDecider : public Decider {
 public:
  explicit PolicyDecider(std::shared_ptr<const Policy> policy);
  VelocityCommand decide(const Observation& obs) override;
  /// The actor's LiDAR branch (Policy::encodeLidar) when the model splits it off.
  bool prepareLidar(const float* lidar) override;
  bool usedPreparedLidar() const override { return used_prepared_; }
  std::string describe() const override;

 private:
  std::shared_ptr<const Policy> policy_;
  std::vector<float> features_;  // the CNN's output when the observation brings the stack
  // prepareLidar(): its input (copied) and the branch's output, until the next decide()
  std::vector<float> prepared_lidar_, lidar_features_;
  bool prepared_ = false, used_prepared_ = false;
};

/// A classical planner (core::Planner) on the observation undone to metres: the newest scan and
/// the state (plannerInputFromObservation), whatever path the observation came by.
class PlannerDecider : public Decider {
 public:
  /// `sim`: the observation layout (bins, LiDAR frames, normalisation) and the decision period.
  PlannerDecider(std::unique_ptr<Planner> planner, const SimConfig& sim);
  VelocityCommand decide(const Observation& obs) override;
  std::string describe() const override;

 private:
  std::unique_ptr<Planner> planner_;
  std::vector<float> ranges_m_;
};

/// What makeDecider builds a decider from.
struct DeciderSpec {
  std::string kind = "policy";  //!< "policy", "apf" or "dwa"
  /// policy: the exported model directory (manifest.json, actor.pt, depth_encoder.pt); the
  /// observation layout and the limits are the manifest's.
  std::string model_dir;
  TorchModelConfig torch;  //!< policy: LibTorch settings
  /// policy: an already loaded model (the nodelets load and check theirs); model_dir is unused.
  std::shared_ptr<const Policy> policy;
  /// apf, dwa: the planner's parameters (config/planners.yaml's section; null: the defaults).
  YAML::Node params;
  std::string params_source = "<defaults>";  //!< names `params` in error messages
  /// apf, dwa: the observation layout, the UAV's limits and the decision period.
  SimConfig sim;
};

/// The decider `spec.kind` names. Throws std::invalid_argument for an unknown kind, ConfigError
/// naming the field for invalid planner parameters or manifest, std::runtime_error if a model
/// does not load.
std::unique_ptr<Decider> makeDecider(const DeciderSpec& spec);

/// Builds a decider's Observation from decoded sensor messages, as the decision nodelets get them:
/// one scan in metres per decision (normalised and kept in the LiDAR history the observation
/// needs, like ObservationBuilder does in the simulator), the depth features and the goal
/// and the UAV's pose and speeds (the pose for the track memory, StateVector, and the goal guide,
/// GoalGuide, as the simulator's observation keeps them). Fixed buffers: assemble() never
/// allocates once the goal guide's planner buffers have grown.
class ObservationAssembler {
 public:
  explicit ObservationAssembler(const DeciderInfo& info);
  /// A new episode, start-up or a time jump: the next scan fills the LiDAR history, the next
  /// pose the track memory, and the goal guide's map starts empty inside `geofence` (the odometry
  /// frame's region the UAV must stay in; unused without the guide).
  void restart(const Region& geofence) {
    history_.reset();
    state_.reset();
    restartGuide(geofence);
  }
  /// The goal guide alone starts over (an empty map inside `geofence`): a new geofence mid-flight.
  void restartGuide(const Region& geofence) {
    guide_.reset(geofence);
    guide_prepared_ = false;
  }
  /// The goal guide's part of the next assemble(), done ahead of it: adds the scan to the guide's
  /// map and plans from the pose to the goal (the same arguments as assemble()'s). The decision
  /// nodelet calls it when the scan and the pose have come and the depth features are still on
  /// their way (the depth CNN takes longer than the LiDAR bins), so that the guide's work leaves
  /// the command's critical path. The next assemble() reads this plan when its scan, goal and
  /// pose equal these; otherwise it updates the guide again. With the same scan and pose (a new
  /// goal) that repeat leaves the map as it was (a point in a cell that holds one changes
  /// nothing): the result is as if nothing had been prepared; a newer pose adds the scan's points
  /// once more, at that pose.
  void prepareGuide(const float* bins_m, double goal_x_m, double goal_y_m, double x_m, double y_m,
                    double yaw_rad);
  /// The LiDAR input that the next assemble() makes of the scan `bins_m` (num_bins metres): the
  /// LiDAR history with it as the newest scan, the history itself unchanged (Decider::prepareLidar
  /// reads it). Points into this object, valid until the next call; null when the decider reads
  /// no LiDAR.
  const float* previewLidar(const float* bins_m);
  /// `bins_m`: the scan (num_bins metres; may be null when the decider reads no LiDAR and has no
  /// goal guide); `features`: may be null when it reads no depth; the goal and the planar pose
  /// in the odometry frame. The result points into this object and `features`, valid until the
  /// next call. One call per decision: each one is a step of the LiDAR history, the track memory
  /// and the goal guide's map (prepared by prepareGuide() or done here).
  Observation assemble(const float* bins_m, const float* features, double goal_x_m, double goal_y_m,
                       double v_mps, double w_radps, double x_m, double y_m, double yaw_rad);
  /// Whether the decider needs the scan: it reads the LiDAR, or its goal guide maps from it.
  bool needsScan() const { return uses_lidar_ || guide_.config().enabled; }
  const GoalGuide& guide() const { return guide_; }
  /// Whether the last assemble() read the plan of prepareGuide() (false: it updated the guide).
  bool usedPreparedGuide() const { return used_prepared_guide_; }

 private:
  LidarDownsampler downsampler_;
  LidarHistory history_;
  StateVector state_;
  GoalGuide guide_;
  bool uses_lidar_;
  std::vector<float> scan_norm_, lidar_in_;  // the newest scan; the LiDAR input
  LidarHistory preview_history_;             // previewLidar(): the history with its scan
  std::vector<float> preview_in_;            // and the LiDAR input it makes
  // prepareGuide(): its inputs (the scan copied: a value, not a pointer that a later message may
  // reuse) and the guide's output, until the next assemble()
  bool guide_prepared_ = false, used_prepared_guide_ = false;
  std::vector<float> prepared_bins_m_;
  bool prepared_has_bins_ = false;
  double prepared_pose_goal_[5] = {};  // x, y, yaw, goal x, goal y
  double prepared_d_m_ = 0, prepared_theta_rad_ = 0;
};

}  // namespace uav_fusion_nav
