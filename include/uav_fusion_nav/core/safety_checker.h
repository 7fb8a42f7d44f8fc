// Collision checking of velocity commands against an OctoMap built from LiDAR clouds: the command
// is rolled out with the simulator's own kinematic model (predictStep), held for the horizon (one
// decision period by default) and followed by a full stop under the acceleration limits. A command
// is safe if that whole manoeuvre keeps d_coll from mapped obstacles: then, whatever comes next, a
// safe continuation (stopping) exists. If the requested command is unsafe, the nearest safe one of
// a small candidate set is chosen, or the UAV stops. Where the UAV is already closer than that
// (the map grew since the last check), a command is safe if its rollout comes no closer than the
// UAV is now: it may leave, turn or stay, but not close in; if the requested command closes in,
// the candidate (backing off included) whose manoeuvre ends farthest from the map is chosen.
// Given the latest scan, the clearance is exact where that scan sees the obstacle: a voxel the
// scan has a point in is represented by those points (less scan_margin_m, for the LiDAR's range
// noise), not by its footprint (which errs low by up to a voxel diagonal), and so are its points
// within reach whose voxel is not occupied (yet); remembered voxels it has no point in keep their
// footprint. Points of the scan that move (ScanPoints::vxy, from ScanMotion) are rolled forward
// with the rollout's time instead, and stay out of the map; where no candidate keeps the clearance
// from them (a walker closing in on a UAV that stopping would not save), the candidate whose
// manoeuvre keeps the most clearance is flown: evading, not stopping.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace octomap {
class OcTree;
}

namespace uav_fusion_nav {

struct SafetyConfig {
  bool enabled = true;        //!< false: pass-through (evaluate the raw planner)
  double resolution_m = 0.1;  //!< metres, OctoMap voxel size (clearances err low by up to one)
  double max_range_m = 5.0;   //!< metres, beams are inserted up to this range
  double band_m = 0.6;        //!< metres, points within +-band of the sensor height are mapped, and
                              //!< occupied voxels within +-band of the flight altitude count
  /// true: points within the band are mapped onto the sensor's horizontal plane (one voxel layer:
  /// a constant-altitude flight meets whatever lies in its band, at any height there), which cuts
  /// the rays cast and the voxels queried about five-fold; false: the band is mapped in 3D.
  bool planar = true;
  double prob_hit = 0.7, prob_miss = 0.4;
  double clamping_min = 0.12, clamping_max = 0.97;
  double horizon_s = 0.4;  //!< seconds the command is held in the rollout (then: stop)
  /// metres from the body centre to mapped obstacles that the rollout must keep: the simulator's
  /// collision distance d_coll (a LiDAR return closer than that ends the episode as a collision)
  double min_clearance_m = 1.0;
  double margin_m = 0.0;  //!< metres added to min_clearance_m (and to the body radius)
  /// metres taken off the clearance to the scan's points (ScanPoints): the LiDAR's range noise, as
  /// the next scan's nearest return can fall short of this one's. 2 sigma of the sim's noise
  /// (0.03 m) by default; 0: the points as measured (noiseless).
  double scan_margin_m = 0.06;
  std::vector<double> speed_scales{1.0, 0.5, 0.25, 0.0};  //!< candidate v = scale * requested v
  std::vector<double> yaw_offsets_radps{0.0,  0.35, -0.35, 0.7,
                                        -0.7, 1.0,  -1.0};  //!< w = requested + offset
  /// m/s: inside the required clearance, backing off at this speed is a candidate too (0: never)
  double reverse_mps = 0.3;
  void validate() const;
};

/// The safety filter's numeric fields, once (the safety filter nodelet's private parameters; a
/// ConfigError names safety.KEY): its validation and parameter reading iterate this table. By
/// hand beside it: enabled, planar, the candidate sets and the OctoMap clamping thresholds (never
/// read from parameters, and unchecked).
inline constexpr NumberField<SafetyConfig> kSafetyFields[] = {
    {"resolution_m", &SafetyConfig::resolution_m, 0.02, 2.0, "m"},
    {"max_range_m", &SafetyConfig::max_range_m, 0.5, 100.0, "m"},
    {"band_m", &SafetyConfig::band_m, 0.05, 10.0, "m"},
    {"prob_hit", &SafetyConfig::prob_hit, 0.5, 1.0, "1"},
    {"prob_miss", &SafetyConfig::prob_miss, 0.0, 0.5, "1"},
    {"horizon_s", &SafetyConfig::horizon_s, 0.1, 10.0, "s"},
    {"min_clearance_m", &SafetyConfig::min_clearance_m, 0.0, 10.0, "m"},
    {"margin_m", &SafetyConfig::margin_m, 0.0, 5.0, "m"},
    {"scan_margin_m", &SafetyConfig::scan_margin_m, 0.0, 1.0, "m"},
    {"reverse_mps", &SafetyConfig::reverse_mps, 0.0, 5.0, "m/s"},
};

/// The latest scan, as passed (or to be passed) to insertCloud (world/odom frame xyz triples,
/// sensor height): the check reads the points of it that insertCloud maps (finite, within +-band
/// of the sensor height).
struct ScanPoints {
  const float* xyz = nullptr;
  size_t num_points = 0;
  double origin_z_m = 0.0;
  /// Optional: vx, vy per point (m/s, the same frame; ScanMotion::velocities()). A point with a
  /// velocity is where it will be at each instant of the rollout, and the map never holds it.
  const float* vxy = nullptr;
};

enum class SafetyAction : uint8_t {
  kPassed = 0,
  kModified = 1,
  kStopped = 2,
  kStale = 3,
  kBypass = 4
};

struct SafetyResult {
  SafetyAction action = SafetyAction::kPassed;
  VelocityCommand applied;
  double min_clearance_m =
      0.0;  //!< along the applied command's rollout (inf when nothing is mapped nearby)
  int candidates_checked = 0;
};

class SafetyChecker {
 public:
  SafetyChecker(const SafetyConfig& config, const UavConfig& uav);
  ~SafetyChecker();

  /// Inserts points (world/odom frame, xyz triples) seen from `origin` by ray casting: voxels
  /// along each beam are marked free, the end point occupied.
  /// `vxy`, if given: vx, vy per point (ScanPoints::vxy); moving points are not inserted (their
  /// beams still clear the voxels they pass).
  void insertCloud(const float* xyz, size_t num_points, double ox, double oy, double oz,
                   const float* vxy = nullptr);
  /// Forgets the map (a new episode is a new world) at once: checks and insertions read an
  /// empty map from here on. The old map is emptied by releaseRetired() (call it off the
  /// critical path, e.g. after the command has gone out) or else by the next reset().
  void reset();
  /// Empties the map the last reset() set aside (its nodes' deletion: about 1 ms for an
  /// episode's); a no-op if there is none.
  void releaseRetired();
  /// Clearance a rollout must keep: max(min_clearance_m, UAV radius) + margin_m.
  double requiredClearance() const;
  /// Checks `requested` from `state` at `altitude_m`. `scan`, if given, is the latest cloud,
  /// inserted already or to be inserted after the check (the safety filter maps it once the
  /// command has gone): where it has points, the clearance is measured to them (see ScanPoints);
  /// occupied voxels it has no point in count with their footprint either way.
  SafetyResult check(const UavState& state, double altitude_m, const VelocityCommand& requested,
                     const ScanPoints& scan = {}) const;
  /// Smallest horizontal clearance (body centre to mapped surface) along the rollout of `cmd`:
  /// held for horizon_s, then braking to rest.
  double rolloutClearance(const UavState& state, double altitude_m, const VelocityCommand& cmd,
                          const ScanPoints& scan = {}) const;
  size_t occupiedVoxels() const;
  const SafetyConfig& config() const { return config_; }

 private:
  /// Footprint (centre x, y and half size) of a voxel column; if it holds points of the scan
  /// (pts_[begin, end)), the clearance is theirs (less scan_margin_m) and the footprint only
  /// bounds their distance from below.
  struct Cell {
    double x, y, half;
    uint32_t begin, end;
  };
  struct Point {
    double x, y;
    uint16_t kz;  // the point's voxel layer (3D)
  };
  struct Mover {
    double x, y, vx, vy;
  };
  struct Column {
    uint32_t slot;         // its index in the window (col_of_)
    uint32_t cell;         // its index in near_
    uint32_t count, fill;  // points in it; where the next one goes in pts_
  };
  /// Whether insertCloud maps the point (finite, within +-band_m of the sensor height `oz`); if so
  /// `z` becomes the height it is mapped at (the sensor plane when planar). The check reads the
  /// scan's points through the same rule.
  bool mappedZ(float x, float y, double oz, float* z) const;
  /// Collects what any rollout from (x, y) can come within the required clearance of (one
  /// OctoMap box query per check; the rollouts then only read near_): the scan's points, grouped
  /// by voxel column, and the footprints of the occupied voxels the scan has no point in.
  void gatherNear(double x, double y, double altitude_m, const ScanPoints& scan) const;
  /// Clearance at (x, y), `t_s` seconds into the rollout (moving points rolled forward to then).
  double clearanceAt(double x, double y, double t_s = 0.0) const;
  /// `end_clearance`, if given: the clearance where the manoeuvre comes to rest.
  double rolloutClearanceNear(const UavState& state, const VelocityCommand& cmd,
                              double* end_clearance = nullptr) const;
  /// Inside the required clearance and `requested` closes in: the candidate (nearest-change set
  /// and backing off at reverse_mps) that comes no closer than `need` and ends farthest away.
  SafetyResult recover(const UavState& state, const VelocityCommand& requested, double need,
                       SafetyResult r) const;
  /// Moving points near and no candidate keeps `need`: the candidate (nearest-change set,
  /// full speed at each yaw offset, backing off) whose rollout keeps the most clearance.
  SafetyResult evade(const UavState& state, const VelocityCommand& requested, SafetyResult r) const;
  /// The change from `requested` to `c`, each component relative to its limit.
  double changeCost(const VelocityCommand& c, const VelocityCommand& requested) const;
  /// MODIFIED, or STOPPED when the applied command is zero; if no candidate was `found`, zero.
  void settle(bool found, const UavState& state, SafetyResult* r) const;
  SafetyConfig config_;
  UavConfig uav_;
  /// An empty map with the config's resolution and sensor model.
  std::unique_ptr<octomap::OcTree> newTree() const;
  std::unique_ptr<octomap::OcTree> tree_;
  std::unique_ptr<octomap::OcTree> spare_;  // empty, or the map before the last reset()
  bool spare_dirty_ = false;                // spare_ holds that map (releaseRetired() empties it)
  double reach_m_ = 0.0;    // farthest a rollout gets from its start, plus the clearance
  double rollout_s_ = 0.0;  // longest rollout: the horizon and a full stop
  int window_ = 0;          // voxel columns across the square of side 2 reach_m_ (bound)
  // Scratch of check(), reserved once (the point buffers grow to the largest scan once).
  mutable std::vector<Cell> near_;
  mutable std::vector<Point> pts_, scan_;
  mutable std::vector<uint32_t> scan_col_;  // scan_[i]'s column in the window
  mutable std::vector<Column> cols_;
  mutable std::vector<Mover> movers_;     // the scan's moving points within reach of a rollout
  mutable std::vector<uint32_t> col_of_;  // window column -> cols_ index + 1 (0: no point)
};

}  // namespace uav_fusion_nav
