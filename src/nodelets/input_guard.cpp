#include "uav_fusion_nav/ros/input_guard.h"

#include <ros/console.h>

#include <algorithm>

namespace uav_fusion_nav {

void DropCounter::add(const std::string& topic, const std::string& cause) {
  std::lock_guard<std::mutex> lock(mu_);
  ++counts_[topic][cause];
}

uint64_t DropCounter::count(const std::string& topic, const std::string& cause) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto t = counts_.find(topic);
  if (t == counts_.end()) return 0;
  const auto c = t->second.find(cause);
  return c == t->second.end() ? 0 : c->second;
}

uint64_t DropCounter::total(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto t = counts_.find(topic);
  uint64_t n = 0;
  if (t != counts_.end()) {
    for (const auto& c : t->second) n += c.second;
  }
  return n;
}

DropCounter::Counts DropCounter::snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counts_;
}

void InputCounter::add(const std::string& topic, Clock::time_point t) {
  std::lock_guard<std::mutex> lock(mu_);
  inputs_.try_emplace(topic).first->second.since = t;
}

void InputCounter::received(const std::string& topic, bool valid, Clock::time_point t) {
  std::lock_guard<std::mutex> lock(mu_);
  auto [it, first] = inputs_.try_emplace(topic);
  Input& in = it->second;
  if (first) in.since = t;
  ++in.received;
  if (valid) {
    ++in.valid;
    in.last_valid = t;
  }
}

void InputCounter::handled(const std::string& topic, double ms) {
  std::lock_guard<std::mutex> lock(mu_);
  Input& in = inputs_[topic];
  in.handled_ms += ms;
  in.handled_max_ms = std::max(in.handled_max_ms, ms);
}

InputCounter::Inputs InputCounter::snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return inputs_;
}

void InputGuard::reject(const std::string& topic, const validation::Defect& d,
                        bool error) noexcept {
  try {
    drops_.add(topic, d.cause);
    uint64_t suppressed = 0;
    {
      std::lock_guard<std::mutex> lock(log_mu_);
      const auto now = Clock::now();
      auto [it, first] = log_.try_emplace({topic, d.cause});
      LogState& s = it->second;
      if (!first && now - s.last < log_period_) {
        ++s.suppressed;
        return;
      }
      s.last = now;
      suppressed = s.suppressed;
      s.suppressed = 0;
    }
    const std::string more =
        suppressed ? " (" + std::to_string(suppressed) + " more since the last report)" : "";
    const std::string who = owner_.empty() ? "" : owner_ + ": ";
    if (error) {
      ROS_ERROR("%sdropped a message on '%s': %s [%s]%s", who.c_str(), topic.c_str(),
                d.detail.c_str(), d.cause.c_str(), more.c_str());
    } else {
      ROS_WARN("%sdropped a message on '%s': %s [%s]%s", who.c_str(), topic.c_str(),
               d.detail.c_str(), d.cause.c_str(), more.c_str());
    }
  } catch (...) {
    // Out of memory while reporting: nothing better to do than to go on.
  }
}

bool TimeJumpDetector::jumpedBack(const ros::Time& stamp, double* back_s) {
  const double back = (newest_ - stamp).toSec();
  if (newest_.isZero() || back <= 0.0) {
    newest_ = stamp;
    return false;
  }
  if (back <= reset_after_s_) return false;  // reordering: the newest stamp stays
  newest_ = stamp;
  if (back_s) *back_s = back;
  return true;
}

bool TimeJumpDetector::clockWentBack(const ros::Time& clock) {
  const bool back = !newest_clock_.isZero() && (newest_clock_ - clock).toSec() > reset_after_s_;
  if (back || clock > newest_clock_) newest_clock_ = clock;
  return back;
}

ros::Time TimeJumpDetector::now() const { return std::max(ros::Time::now(), newest_); }

}  // namespace uav_fusion_nav
