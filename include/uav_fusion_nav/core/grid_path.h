// Shortest collision-free paths on an occupancy grid of the true layout: the privileged planner
// behind the feasibility oracle and the scenario generator's feasibility check. Obstacles are
// inflated by a clearance (d_coll plus a margin), the arena boundary by its own margin; the search
// is 8-connected A* with an optional cost for flying close to obstacles, and the grid path is
// shortened by line-of-sight shortcuts that never narrow its tightest clearance.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/planner.h"
#include "uav_fusion_nav/core/scenario.h"

namespace uav_fusion_nav {

struct GridPathConfig {
  double resolution_m = 0.1;       //!< metres per grid cell
  double clearance_m = 1.1;        //!< metres: free cells are at least this far from obstacles
  double boundary_margin_m = 0.3;  //!< metres: free cells are at least this far inside the arena
  double min_height_m = 1.0;       //!< metres: obstacles lower than this are flown over
  /// metres: below this clearance a cell costs extra (0 disables the cost: the pure shortest path)
  double preferred_clearance_m = 0.0;
  double clearance_weight = 3.0;  //!< extra cost per metre of path at zero excess clearance
  void validate() const;          //!< throws ConfigError naming the field (prefix "grid.")
};

/// The grid planner's fields, once (never parsed: the goal guide, the oracle, the reward's goal
/// field and the scenario check fill them in code; a ConfigError names grid.KEY).
inline constexpr NumberField<GridPathConfig> kGridPathFields[] = {
    {"resolution_m", &GridPathConfig::resolution_m, 0.01, 1.0, "m"},
    {"clearance_m", &GridPathConfig::clearance_m, 0.0, 10.0, "m"},
    {"boundary_margin_m", &GridPathConfig::boundary_margin_m, 0.0, 10.0, "m"},
    {"min_height_m", &GridPathConfig::min_height_m, 0.0, 100.0, "m"},
    {"preferred_clearance_m", &GridPathConfig::preferred_clearance_m, 0.0, 20.0, "m"},
    {"clearance_weight", &GridPathConfig::clearance_weight, 0.0, 1000.0, "1/m"},
};

struct GridPath {
  bool found = false;
  std::vector<Point2> waypoints;  //!< world frame, start first, goal last (after shortcuts)
  double length_m = 0.0;          //!< length of the waypoint polyline
  double min_clearance_m = 0.0;   //!< smallest obstacle clearance along it (capped at the cap)
  int expanded = 0;               //!< A* expansions (diagnostics)
};

/// Reusable planner: the grid buffers are kept between calls (no allocation once sized).
class GridPathPlanner {
 public:
  explicit GridPathPlanner(const GridPathConfig& config = {});

  /// Plans from (sx, sy) to (gx, gy) in `arena` among `obstacles`. The path is not found if
  /// either end lies in an inflated obstacle or outside the arena margin, or if no free path joins
  /// them.
  GridPath plan(const std::vector<Obstacle>& obstacles, const Region& arena, double sx, double sy,
                double gx, double gy);

  /// Geodesic distance to one goal from every free cell (Dijkstra outward from the goal,
  /// 16-connected, so that a distance in the open is within 3 % of the straight line): the
  /// privileged progress measure of the training reward (RewardConfig::progress). Returns false,
  /// leaving every distance infinite, when the goal lies in an inflated obstacle or outside the
  /// arena margin. Replaces the last plan()'s clearance grid.
  bool buildGoalField(const std::vector<Obstacle>& obstacles, const Region& arena, double gx,
                      double gy);
  /// Metres to the goal of the last buildGoalField() along the shortest free path: bilinear over
  /// the surrounding cells that the goal reaches; infinity where none of them does.
  double goalDistance(double x, double y) const;

  /// A perceived map instead of a known layout: starts an empty map of `arena` (only its boundary
  /// margin blocked), to which addObstaclePoint() adds what the sensors return. Replaces the
  /// clearance grid of the last plan() or buildGoalField().
  void clearMap(const Region& arena);
  /// Adds an obstacle surface point at (x, y) to the map: each cell within the cap of it keeps the
  /// smaller of its clearance and its distance from the point. Points in a cell that already holds
  /// one, or outside the grid, change nothing (bounded work per point, none for a point seen
  /// again).
  void addObstaclePoint(double x, double y);
  /// Plans on the current clearance grid (the last plan()'s layout, or clearMap() and its points)
  /// as plan() does. With `relax_start`, a start closer to an obstacle than clearance_m (a UAV
  /// that has come close) plans at its own clearance, down to half of clearance_m, instead of
  /// finding no path.
  GridPath replan(double sx, double sy, double gx, double gy, bool relax_start = false);
  /// The same into `out`, reusing its waypoints' storage: with the planner's own buffers, no
  /// allocation once they have grown (the goal guide's per-decision call).
  void replan(double sx, double sy, double gx, double gy, bool relax_start, GridPath* out);

  const GridPathConfig& config() const { return config_; }
  /// Clearance of a world point after the last plan() (metres, capped), for tests and tools.
  double clearanceAt(double x, double y) const;

 private:
  void buildClearance(const std::vector<Obstacle>& obstacles, const Region& arena);
  void blockOutsideMargin(const Region& arena);
  int cell(double x, double y) const;
  bool lineClear(int a, int b, double min_clearance) const;

  GridPathConfig config_;
  Region arena_;
  int nx_ = 0, ny_ = 0;
  double cap_m_ = 0.0;
  std::vector<float> clearance_;  // metres to the nearest obstacle surface, capped at cap_m_
  std::vector<float> g_;
  std::vector<int32_t> parent_;
  std::vector<uint8_t> closed_;
  std::vector<std::pair<float, int>> open_;  // replan()'s A* heap (f, cell)
  std::vector<int> cells_, kept_;            // replan()'s grid path and its shortcut cells
  std::vector<float> field_;  // buildGoalField(): metres to the goal, infinity where unreached
  std::vector<uint8_t> point_cell_;  // addObstaclePoint(): the cell already holds a point
  // replan()'s heuristic: std::hypot(di, dj) of a cell offset (|di| + nx * |dj|), filled as A*
  // first needs each (negative: not yet); the same values as calling hypot, without its cost.
  std::vector<double> offset_hypot_;
  int offset_nx_ = 0;  // the grid width offset_hypot_ is indexed with
};

}  // namespace uav_fusion_nav
