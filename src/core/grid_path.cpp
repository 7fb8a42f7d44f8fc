#include "uav_fusion_nav/core/grid_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

void GridPathConfig::validate() const { validateFields(kGridPathFields, *this, "grid."); }

GridPathPlanner::GridPathPlanner(const GridPathConfig& config) : config_(config) {
  config_.validate();
  cap_m_ = std::max(config_.clearance_m, config_.preferred_clearance_m) + 0.5;
}

int GridPathPlanner::cell(double x, double y) const {
  const int i = static_cast<int>(std::floor((x - arena_.x_min) / config_.resolution_m));
  const int j = static_cast<int>(std::floor((y - arena_.y_min) / config_.resolution_m));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return -1;
  return j * nx_ + i;
}

double GridPathPlanner::clearanceAt(double x, double y) const {
  const int c = cell(x, y);
  return c < 0 ? 0.0 : clearance_[c];
}

void GridPathPlanner::blockOutsideMargin(const Region& arena) {
  const double res = config_.resolution_m;
  arena_ = arena;
  nx_ = std::max(1, static_cast<int>(std::ceil((arena.x_max - arena.x_min) / res)));
  ny_ = std::max(1, static_cast<int>(std::ceil((arena.y_max - arena.y_min) / res)));
  const size_t n = static_cast<size_t>(nx_) * ny_;
  clearance_.assign(n, static_cast<float>(cap_m_));
  // Cells outside the boundary margin are blocked (clearance 0): the centre must stay inside.
  const double m = config_.boundary_margin_m;
  for (int j = 0; j < ny_; ++j) {
    const double y = arena.y_min + (j + 0.5) * res;
    for (int i = 0; i < nx_; ++i) {
      const double x = arena.x_min + (i + 0.5) * res;
      if (x < arena.x_min + m || x > arena.x_max - m || y < arena.y_min + m ||
          y > arena.y_max - m) {
        clearance_[static_cast<size_t>(j) * nx_ + i] = 0.f;
      }
    }
  }
}

void GridPathPlanner::buildClearance(const std::vector<Obstacle>& obstacles, const Region& arena) {
  blockOutsideMargin(arena);
  const double res = config_.resolution_m;
  // Each obstacle stamps the cells within its bounding circle plus the cap.
  for (const Obstacle& o : obstacles) {
    if (o.height_m < config_.min_height_m) continue;
    const double reach = o.boundingRadius() + cap_m_;
    const int i0 = std::max(0, static_cast<int>(std::floor((o.x_m - reach - arena.x_min) / res)));
    const int i1 =
        std::min(nx_ - 1, static_cast<int>(std::floor((o.x_m + reach - arena.x_min) / res)));
    const int j0 = std::max(0, static_cast<int>(std::floor((o.y_m - reach - arena.y_min) / res)));
    const int j1 =
        std::min(ny_ - 1, static_cast<int>(std::floor((o.y_m + reach - arena.y_min) / res)));
    for (int j = j0; j <= j1; ++j) {
      const double y = arena.y_min + (j + 0.5) * res;
      for (int i = i0; i <= i1; ++i) {
        const double x = arena.x_min + (i + 0.5) * res;
        float& c = clearance_[static_cast<size_t>(j) * nx_ + i];
        const double d = std::max(0.0, o.signedDistance(x, y));
        if (d < c) c = static_cast<float>(d);
      }
    }
  }
}

bool GridPathPlanner::lineClear(int a, int b, double min_clearance) const {
  const double ax = (a % nx_) + 0.5, ay = (a / nx_) + 0.5;
  const double bx = (b % nx_) + 0.5, by = (b / nx_) + 0.5;
  const int samples = static_cast<int>(std::ceil(2.0 * std::hypot(bx - ax, by - ay))) + 1;
  for (int k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) / samples;
    const int i = static_cast<int>(ax + t * (bx - ax));
    const int j = static_cast<int>(ay + t * (by - ay));
    if (clearance_[static_cast<size_t>(j) * nx_ + i] < min_clearance) return false;
  }
  return true;
}

void GridPathPlanner::clearMap(const Region& arena) {
  blockOutsideMargin(arena);
  point_cell_.assign(clearance_.size(), 0);
}

void GridPathPlanner::addObstaclePoint(double px, double py) {
  const int pc = cell(px, py);
  if (pc < 0 || point_cell_.size() != clearance_.size() || point_cell_[pc]) return;
  point_cell_[pc] = 1;
  const double res = config_.resolution_m;
  const int pi = pc % nx_, pj = pc / nx_;
  const int reach = static_cast<int>(std::ceil(cap_m_ / res));
  for (int j = std::max(0, pj - reach); j <= std::min(ny_ - 1, pj + reach); ++j) {
    const double dy = arena_.y_min + (j + 0.5) * res - py;
    for (int i = std::max(0, pi - reach); i <= std::min(nx_ - 1, pi + reach); ++i) {
      const double dx = arena_.x_min + (i + 0.5) * res - px;
      float& c = clearance_[static_cast<size_t>(j) * nx_ + i];
      // hypot (slow) only where the cell may get closer: the squared test with a margin far
      // above its rounding skips only cells hypot would leave as they are.
      const double c2 = static_cast<double>(c) * c;
      if (dx * dx + dy * dy >= c2 * (1.0 + 1e-9)) continue;
      const double d = std::hypot(dx, dy);
      if (d < c) c = static_cast<float>(d);
    }
  }
}

GridPath GridPathPlanner::plan(const std::vector<Obstacle>& obstacles, const Region& arena,
                               double sx, double sy, double gx, double gy) {
  buildClearance(obstacles, arena);
  return replan(sx, sy, gx, gy);
}

GridPath GridPathPlanner::replan(double sx, double sy, double gx, double gy, bool relax_start) {
  GridPath out;
  replan(sx, sy, gx, gy, relax_start, &out);
  return out;
}

void GridPathPlanner::replan(double sx, double sy, double gx, double gy, bool relax_start,
                             GridPath* result) {
  GridPath& out = *result;
  out.found = false;
  out.waypoints.clear();  // keeps its capacity
  out.length_m = out.min_clearance_m = 0.0;
  out.expanded = 0;
  const int s = cell(sx, sy), g = cell(gx, gy);
  double need = config_.clearance_m;
  if (s < 0 || g < 0) return;
  if (relax_start) need = std::min(need, std::max<double>(clearance_[s], 0.5 * need));
  if (clearance_[s] < need || clearance_[g] < need) return;
  const double res = config_.resolution_m;
  const size_t n = clearance_.size();
  g_.assign(n, std::numeric_limits<float>::infinity());
  parent_.assign(n, -1);
  closed_.assign(n, 0);
  const double pref = config_.preferred_clearance_m;
  // Cost of entering a cell per metre of path: 1, plus the weight times the clearance shortfall.
  auto cellCost = [&](int c) {
    if (pref <= 0.0) return 1.0;
    return 1.0 + config_.clearance_weight * std::max(0.0, pref - clearance_[c]) / pref;
  };
  const int gi = g % nx_, gj = g / nx_;
  if (offset_hypot_.size() != n || offset_nx_ != nx_) {
    offset_hypot_.assign(n, -1.0);
    offset_nx_ = nx_;
  }
  auto h = [&](int i, int j) {  // of cell (i, j)
    const int di = std::abs(i - gi), dj = std::abs(j - gj);
    double& d = offset_hypot_[static_cast<size_t>(dj) * nx_ + di];
    if (d < 0.0) d = std::hypot(di, dj);
    return res * d;
  };
  // A min-heap on a member vector: no allocation once it has grown (std::priority_queue owns its
  // storage and would allocate on every call).
  open_.clear();
  auto push = [&](float f, int c) {
    open_.push_back({f, c});
    std::push_heap(open_.begin(), open_.end(), std::greater<>());
  };
  g_[s] = 0.f;
  push(static_cast<float>(h(s % nx_, s / nx_)), s);
  static constexpr int kDi[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDj[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), std::greater<>());
    const int c = open_.back().second;
    open_.pop_back();
    if (closed_[c]) continue;
    closed_[c] = 1;
    ++out.expanded;
    if (c == g) break;
    const int ci = c % nx_, cj = c / nx_;
    for (int k = 0; k < 8; ++k) {
      const int ni = ci + kDi[k], nj = cj + kDj[k];
      if (ni < 0 || nj < 0 || ni >= nx_ || nj >= ny_) continue;
      const int nc = nj * nx_ + ni;
      if (closed_[nc] || clearance_[nc] < need) continue;
      const double step = (k < 4 ? 1.0 : std::sqrt(2.0)) * res;
      const float cand = static_cast<float>(g_[c] + step * cellCost(nc));
      if (cand < g_[nc]) {
        g_[nc] = cand;
        parent_[nc] = c;
        push(static_cast<float>(cand + h(ni, nj)), nc);
      }
    }
  }
  if (!closed_[g]) return;
  std::vector<int>& cells = cells_;
  cells.clear();
  for (int c = g; c != -1; c = parent_[c]) cells.push_back(c);
  std::reverse(cells.begin(), cells.end());

  // Line-of-sight shortcuts: from each kept cell, go as far along the grid path as a straight
  // segment stays at least as clear as the grid path itself was over that stretch (for the pure
  // shortest path: merely free).
  std::vector<int>& kept = kept_;
  kept.assign(1, cells.front());
  size_t i = 0;
  while (i + 1 < cells.size()) {
    size_t j = i + 1;
    float path_min = clearance_[cells[j]];
    while (j + 1 < cells.size()) {
      const float next_min = std::min(path_min, clearance_[cells[j + 1]]);
      const double thr = pref > 0.0 ? std::max(need, std::min<double>(pref, next_min)) : need;
      if (!lineClear(cells[i], cells[j + 1], thr)) break;
      path_min = next_min;
      ++j;
    }
    kept.push_back(cells[j]);
    i = j;
  }
  out.found = true;
  out.min_clearance_m = cap_m_;
  for (int c : cells) out.min_clearance_m = std::min<double>(out.min_clearance_m, clearance_[c]);
  out.waypoints.push_back({sx, sy});
  for (size_t k = 1; k + 1 < kept.size(); ++k) {
    out.waypoints.push_back(
        {arena_.x_min + (kept[k] % nx_ + 0.5) * res, arena_.y_min + (kept[k] / nx_ + 0.5) * res});
  }
  out.waypoints.push_back({gx, gy});
  for (size_t k = 1; k < out.waypoints.size(); ++k) {
    out.length_m += std::hypot(out.waypoints[k].x - out.waypoints[k - 1].x,
                               out.waypoints[k].y - out.waypoints[k - 1].y);
  }
}

bool GridPathPlanner::buildGoalField(const std::vector<Obstacle>& obstacles, const Region& arena,
                                     double gx, double gy) {
  buildClearance(obstacles, arena);
  const float inf = std::numeric_limits<float>::infinity();
  field_.assign(clearance_.size(), inf);
  const double need = config_.clearance_m, res = config_.resolution_m;
  const int g = cell(gx, gy);
  if (g < 0 || clearance_[g] < need) return false;
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  // The goal's cell and its free neighbours start at their true distance to the goal point.
  const int gi = g % nx_, gj = g / nx_;
  for (int j = std::max(0, gj - 1); j <= std::min(ny_ - 1, gj + 1); ++j) {
    for (int i = std::max(0, gi - 1); i <= std::min(nx_ - 1, gi + 1); ++i) {
      const int c = j * nx_ + i;
      if (clearance_[c] < need) continue;
      field_[c] = static_cast<float>(
          std::hypot(arena.x_min + (i + 0.5) * res - gx, arena.y_min + (j + 0.5) * res - gy));
      open.push({field_[c], c});
    }
  }
  // 16 moves: the 8 neighbours and the 8 knight's moves, which pass two cells that must be free.
  static constexpr int kDi[16] = {1, -1, 0, 0, 1, 1, -1, -1, 2, 2, -2, -2, 1, 1, -1, -1};
  static constexpr int kDj[16] = {0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 2, -2, 2, -2};
  auto freeCell = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < nx_ && j < ny_ && clearance_[j * nx_ + i] >= need;
  };
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > field_[c]) continue;
    const int ci = c % nx_, cj = c / nx_;
    for (int k = 0; k < 16; ++k) {
      const int di = kDi[k], dj = kDj[k];
      if (!freeCell(ci + di, cj + dj)) continue;
      if (k >= 8) {  // the two cells a knight's move passes: one straight step, one diagonal
        const int si = std::abs(di) == 2 ? di / 2 : 0, sj = std::abs(dj) == 2 ? dj / 2 : 0;
        if (!freeCell(ci + si, cj + sj) || !freeCell(ci + di - si, cj + dj - sj)) continue;
      }
      const int nc = (cj + dj) * nx_ + ci + di;
      const float cand = static_cast<float>(d + res * std::hypot(di, dj));
      if (cand < field_[nc]) {
        field_[nc] = cand;
        open.push({cand, nc});
      }
    }
  }
  return true;
}

double GridPathPlanner::goalDistance(double x, double y) const {
  if (field_.empty()) return std::numeric_limits<double>::infinity();
  const double res = config_.resolution_m;
  // Bilinear between the four cell centres around (x, y), over those the goal reaches.
  const double u = (x - arena_.x_min) / res - 0.5, v = (y - arena_.y_min) / res - 0.5;
  const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
  const double fu = u - i0, fv = v - j0;
  double sum = 0.0, wsum = 0.0, plain = 0.0;
  int finite = 0;
  for (int dj = 0; dj <= 1; ++dj) {
    for (int di = 0; di <= 1; ++di) {
      const int i = std::clamp(i0 + di, 0, nx_ - 1), j = std::clamp(j0 + dj, 0, ny_ - 1);
      const float f = field_[static_cast<size_t>(j) * nx_ + i];
      if (!std::isfinite(f)) continue;
      const double w = (di ? fu : 1.0 - fu) * (dj ? fv : 1.0 - fv);
      sum += w * f;
      wsum += w;
      plain += f;
      ++finite;
    }
  }
  if (finite == 0) return std::numeric_limits<double>::infinity();
  return wsum > 1e-9 ? sum / wsum : plain / finite;  // on a reached cell's edge: their mean
}

}  // namespace uav_fusion_nav
