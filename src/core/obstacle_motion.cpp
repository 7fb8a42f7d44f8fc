#include "uav_fusion_nav/core/obstacle_motion.h"

#include <algorithm>
#include <cmath>

namespace uav_fusion_nav {

double reflectInto(double p0, double v, double t, double half, double* v_out) {
  if (half <= 0.0) {
    *v_out = 0.0;
    return 0.0;
  }
  // Unfold onto a circle of length 4 half: [0, 2 half) is the way up, [2 half, 4 half) back.
  const double period = 4.0 * half;
  double s = std::fmod(p0 + half + v * t, period);
  if (s < 0.0) s += period;
  if (s <= 2.0 * half) {
    *v_out = v;
    return s - half;
  }
  *v_out = -v;
  return 3.0 * half - s;
}

ObstacleMotion ObstacleMotion::shuttle(size_t obstacle, double cx, double cy, double ux, double uy,
                                       double half_u, double half_n, double u0, double n0,
                                       double vu, double vn) {
  ObstacleMotion m;
  m.kind_ = Kind::kShuttle;
  m.obstacle_ = obstacle;
  const double norm = std::hypot(ux, uy);
  m.cx_ = cx;
  m.cy_ = cy;
  m.ux_ = norm > 0 ? ux / norm : 1.0;
  m.uy_ = norm > 0 ? uy / norm : 0.0;
  m.half_u_ = std::max(0.0, half_u);
  m.half_n_ = std::max(0.0, half_n);
  m.u0_ = std::clamp(u0, -m.half_u_, m.half_u_);
  m.n0_ = std::clamp(n0, -m.half_n_, m.half_n_);
  m.vu_ = m.half_u_ > 0 ? vu : 0.0;
  m.vn_ = m.half_n_ > 0 ? vn : 0.0;
  return m;
}

ObstacleMotion ObstacleMotion::waypoints(size_t obstacle, double x0, double y0, double x_min,
                                         double x_max, double y_min, double y_max, double speed_lo,
                                         double speed_hi, const Rng& rng) {
  ObstacleMotion m;
  m.kind_ = Kind::kWaypoints;
  m.obstacle_ = obstacle;
  m.x_min_ = x_min;
  m.x_max_ = x_max;
  m.y_min_ = y_min;
  m.y_max_ = y_max;
  m.speed_lo_ = speed_lo;
  m.speed_hi_ = speed_hi;
  m.rng_ = rng;
  m.legs_.push_back({0.0, x0, y0, 0.0, 0.0, 0.0});  // a zero-length leg: where it stands at 0
  return m;
}

double ObstacleMotion::maxSpeed() const {
  return kind_ == Kind::kShuttle ? std::hypot(vu_, vn_) : speed_hi_;
}

void ObstacleMotion::extendTo(double t_s) const {
  while (legs_.back().t0_s + legs_.back().duration_s <= t_s) {
    const Leg& last = legs_.back();
    const double x = last.x0 + last.vx * last.duration_s, y = last.y0 + last.vy * last.duration_s;
    const double tx = rng_.uniform(x_min_, x_max_), ty = rng_.uniform(y_min_, y_max_);
    const double speed = speed_lo_ == speed_hi_ ? speed_lo_ : rng_.uniform(speed_lo_, speed_hi_);
    const double len = std::hypot(tx - x, ty - y);
    // A leg shorter than 1 mm (a region of one point) still takes time, so the loop ends.
    const double duration = std::max(len, 1e-3) / std::max(speed, 1e-3);
    legs_.push_back(
        {last.t0_s + last.duration_s, x, y, (tx - x) / duration, (ty - y) / duration, duration});
  }
}

MotionState ObstacleMotion::at(double t_s) const {
  t_s = std::max(0.0, t_s);
  MotionState s;
  if (kind_ == Kind::kShuttle) {
    double vu, vn;
    const double u = reflectInto(u0_, vu_, t_s, half_u_, &vu);
    const double n = reflectInto(n0_, vn_, t_s, half_n_, &vn);
    s.x_m = cx_ + u * ux_ - n * uy_;
    s.y_m = cy_ + u * uy_ + n * ux_;
    s.vx_mps = vu * ux_ - vn * uy_;
    s.vy_mps = vu * uy_ + vn * ux_;
    return s;
  }
  extendTo(t_s);
  // The leg under way: the last one starting at or before t (legs are sorted by start).
  const auto it = std::upper_bound(legs_.begin(), legs_.end(), t_s,
                                   [](double t, const Leg& l) { return t < l.t0_s; });
  const Leg& l = *(it - 1);
  const double dt = std::min(t_s - l.t0_s, l.duration_s);
  s.x_m = l.x0 + l.vx * dt;
  s.y_m = l.y0 + l.vy * dt;
  s.vx_mps = l.vx;
  s.vy_mps = l.vy;
  return s;
}

}  // namespace uav_fusion_nav
