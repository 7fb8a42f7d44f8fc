#include "uav_fusion_nav/ros/health.h"

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <ros/console.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <utility>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

namespace {
using Status = diagnostic_msgs::DiagnosticStatus;

std::string fixed(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

/// Adds "<what> time mean/p99/max (ms)" of one window ("n/a" when it had no sample).
void addTimes(const std::string& what, const WindowStats::Summary& s,
              diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const bool any = s.n > 0;
  stat.add(what + " time mean (ms)", any ? fixed(s.mean, 3) : "n/a");
  stat.add(what + " time p99 (ms)", any ? fixed(s.p99, 3) : "n/a");
  stat.add(what + " time max (ms)", any ? fixed(s.max, 3) : "n/a");
}

/// An OK status's message, unless an earlier part already set one or found a problem.
void okMessage(diagnostic_updater::DiagnosticStatusWrapper& stat, const std::string& text) {
  if (stat.level == Status::OK && stat.message.empty()) stat.message = text;
}

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0 || buf[0] == '\0') return "none";
  return buf;
}
}  // namespace

void HealthConfig::validate() const {
  validateFields(kHealthFields, *this, "diagnostics.");
  if (max_rate_hz > 0.0 && max_rate_hz < min_rate_hz) {
    throw ConfigError("diagnostics.max_rate_hz", "must be 0 (no check) or >= min_rate_hz");
  }
}

// ---- WindowStats
// ---------------------------------------------------------------------------------
void WindowStats::add(double value) {
  std::lock_guard<std::mutex> lock(mu_);
  if (samples_.size() < kMaxSamples) samples_.push_back(value);
}

WindowStats::Summary WindowStats::take() {
  std::vector<double> v;
  {
    std::lock_guard<std::mutex> lock(mu_);
    v.swap(samples_);
  }
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  const size_t rank = static_cast<size_t>(std::ceil(0.99 * v.size())) - 1;  // nearest rank
  std::nth_element(v.begin(), v.begin() + rank, v.end());
  s.p99 = v[rank];
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

// ---- InputReport
// ---------------------------------------------------------------------------------
void InputReport::report(const InputCounter::Inputs& inputs, const DropCounter::Counts& drops,
                         Clock::time_point now, diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::vector<std::pair<int, std::string>> findings;  // level, text: merged worst first
  auto find = [&findings](int level, std::string text) {
    findings.emplace_back(level, std::move(text));
  };
  std::vector<std::string> topics;
  for (const auto& in : inputs) topics.push_back(in.first);
  for (const auto& d : drops) {
    if (!inputs.count(d.first)) topics.push_back(d.first);  // e.g. a failure counted on no input
  }
  for (const std::string& topic : topics) {
    const auto in = inputs.find(topic);
    const InputRole role = roles_.count(topic) ? roles_.at(topic) : InputRole::kRequired;
    if (in != inputs.end()) {
      const InputCounter::Input& c = in->second;
      const auto p = prev_.find(topic);
      const Clock::time_point from = have_prev_ ? prev_t_ : c.since;
      const double window_s = std::chrono::duration<double>(now - from).count();
      const uint64_t before = p == prev_.end() ? 0 : p->second.valid;
      const double rate = window_s > 0.0 ? (c.valid - before) / window_s : 0.0;
      const double silent_s =
          std::chrono::duration<double>(now - (c.valid ? c.last_valid : c.since)).count();
      stat.add(topic + ": rate (Hz)", fixed(rate));
      stat.add(topic + ": received", c.received);
      stat.add(topic + ": last valid (s ago)", c.valid ? fixed(silent_s) : "never");
      // wall time in the callback (validation and the work), over the window and since start
      const double ms_before = p == prev_.end() ? 0.0 : p->second.handled_ms;
      const uint64_t n_before = p == prev_.end() ? 0 : p->second.received;
      const uint64_t n_window = c.received - n_before;
      stat.add(topic + ": handling time mean (ms)",
               n_window ? fixed((c.handled_ms - ms_before) / n_window, 3) : "n/a");
      stat.add(topic + ": handling time mean since start (ms)",
               c.received ? fixed(c.handled_ms / c.received, 3) : "n/a");
      stat.add(topic + ": handling time max since start (ms)", fixed(c.handled_max_ms, 3));
      if (role != InputRole::kEvent) {
        if (silent_s > config_.stale_after_s) {
          const std::string what =
              c.valid ? "no valid message on " + topic + " for " + fixed(silent_s, 1) + " s"
                      : "no valid message on " + topic + " yet (" + fixed(silent_s, 1) + " s)";
          find(role == InputRole::kRequired ? Status::ERROR : Status::WARN,
               what + (role == InputRole::kRequired ? " (stale)" : ""));
        } else if (have_prev_ && config_.min_rate_hz > 0.0 && rate < config_.min_rate_hz) {
          find(Status::WARN, topic + " at " + fixed(rate, 1) + " Hz, below " +
                                 fixed(config_.min_rate_hz, 1) + " Hz");
        } else if (have_prev_ && config_.max_rate_hz > 0.0 && rate > config_.max_rate_hz) {
          find(Status::WARN, topic + " at " + fixed(rate, 1) + " Hz, above " +
                                 fixed(config_.max_rate_hz, 1) + " Hz");
        }
      }
    }
    uint64_t total = 0;
    const auto d = drops.find(topic);
    if (d != drops.end()) {
      const auto pd = prev_drops_.find(topic);
      for (const auto& [cause, n] : d->second) {
        total += n;
        stat.add(topic + ": dropped (" + cause + ")", n);
        uint64_t before = 0;
        if (pd != prev_drops_.end() && pd->second.count(cause)) before = pd->second.at(cause);
        if (n > before) {
          find(Status::WARN,
               "dropped " + std::to_string(n - before) + " on " + topic + " (" + cause + ")");
        }
      }
    }
    stat.add(topic + ": dropped", total);
  }
  std::stable_sort(findings.begin(), findings.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [level, text] : findings) stat.mergeSummary(level, text);
  prev_ = inputs;
  prev_drops_ = drops;
  prev_t_ = now;
  have_prev_ = true;
}

// ---- DecisionMonitor
// -----------------------------------------------------------------------------
void DecisionMonitor::record(double total_ms, bool stale) {
  std::lock_guard<std::mutex> lock(mu_);
  if (stale) {
    ++stale_;
    ++window_stale_;
    return;
  }
  ++decisions_;
  ++window_decisions_;
  time_ms_.add(total_ms);
}

void DecisionMonitor::recordFailure() {
  std::lock_guard<std::mutex> lock(mu_);
  ++failures_;
  ++window_failures_;
}

void DecisionMonitor::report(double window_s, const HealthConfig& c,
                             diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mu_);
  const WindowStats::Summary t = time_ms_.take();
  const double rate = window_s > 0.0 ? window_decisions_ / window_s : 0.0;
  stat.add("decisions", decisions_);
  stat.add("decision rate (Hz)", fixed(rate));
  addTimes("decision", t, stat);
  stat.add("watchdog zero commands", stale_);
  stat.add("failed decisions", failures_);
  okMessage(stat, "deciding at " + fixed(rate, 1) + " Hz");
  if (window_stale_) {
    stat.mergeSummary(Status::WARN, "inputs stale: " + std::to_string(window_stale_) +
                                        " zero command(s) from the watchdog");
  }
  if (window_failures_) {
    stat.mergeSummary(Status::WARN, std::to_string(window_failures_) +
                                        " failed decision(s) answered with zero velocity");
  }
  if (c.max_time_ms > 0.0 && t.n && t.max > c.max_time_ms) {
    stat.mergeSummary(Status::WARN, "slow decision: " + fixed(t.max, 1) + " ms > " +
                                        fixed(c.max_time_ms, 1) + " ms");
  }
  window_decisions_ = window_stale_ = window_failures_ = 0;
}

// ---- SafetyMonitor
// -------------------------------------------------------------------------------
const char* SafetyMonitor::actionName(int action) {
  static const char* const kNames[kActions] = {"PASSED", "MODIFIED", "STOPPED", "STALE", "BYPASS"};
  return action >= 0 && action < kActions ? kNames[action] : "UNKNOWN";
}

void SafetyMonitor::record(int action, double check_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  if (action < 0 || action >= kActions) return;
  ++total_[action];
  ++window_[action];
  check_ms_.add(check_ms);
}

void SafetyMonitor::report(double window_s, const HealthConfig& c,
                           diagnostic_updater::DiagnosticStatusWrapper& stat) {
  enum { kPassed, kModified, kStopped, kStale, kBypass };
  std::lock_guard<std::mutex> lock(mu_);
  const WindowStats::Summary t = check_ms_.take();
  uint64_t commands = 0;
  for (int a = 0; a < kActions; ++a) {
    commands += total_[a];
    stat.add(std::string("commands ") + actionName(a), total_[a]);
  }
  stat.add("commands", commands);
  const uint64_t interventions = total_[kModified] + total_[kStopped] + total_[kStale];
  const uint64_t recent = window_[kModified] + window_[kStopped] + window_[kStale];
  stat.add("interventions", interventions);
  stat.add("interventions in window", recent);
  addTimes("check", t, stat);
  okMessage(stat, recent ? std::to_string(recent) + " command(s) changed in the last " +
                               fixed(window_s, 1) + " s"
                         : "commands passed unchanged");
  if (window_[kStale]) {
    stat.mergeSummary(Status::WARN, "odom or cloud stale: " + std::to_string(window_[kStale]) +
                                        " command(s) replaced by zero");
  }
  if (window_[kBypass]) {
    stat.mergeSummary(Status::WARN, "pass-through: commands are not checked");
  }
  if (c.max_time_ms > 0.0 && t.n && t.max > c.max_time_ms) {
    stat.mergeSummary(Status::WARN, "slow check: " + fixed(t.max, 1) + " ms > " +
                                        fixed(c.max_time_ms, 1) + " ms");
  }
  window_.fill(0);
}

// ---- Health
// --------------------------------------------------------------------------------------
namespace {
HealthConfig loadHealthConfig(const ros::NodeHandle& pnh) {
  HealthConfig c;
  ros_params::getFields(pnh, kHealthFields, c, "diagnostics");
  ros_params::get(pnh, "diagnostics/hardware_id", c.hardware_id);
  ros_params::validate(pnh, "", c);
  if (c.hardware_id.empty()) c.hardware_id = hostName();
  return c;
}

HealthConfig loadOrRefuse(const std::string& name, const ros::NodeHandle& pnh) {
  try {
    return loadHealthConfig(pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("%s refuses to start: %s", name.c_str(), e.what());
    throw;
  }
}
}  // namespace

Health::Health(const std::string& nodelet_name, const std::string& title, ros::NodeHandle& nh,
               ros::NodeHandle& pnh, const InputGuard& guard)
    : name_(nodelet_name),
      nh_(nh),
      guard_(guard),
      config_(loadOrRefuse(nodelet_name, pnh)),
      inputs_(config_) {
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, nodelet_name);
  updater_->setHardwareID(config_.hardware_id);
  updater_->add(title, this, &Health::run);
}

void Health::setRole(const std::string& topic, InputRole role) {
  inputs_.setRole(nh_.resolveName(topic), role);
}

void Health::start() {
  last_ = InputReport::Clock::now();
  timer_ = nh_.createWallTimer(ros::WallDuration(config_.period_s), &Health::onTimer, this);
}

void Health::onTimer(const ros::WallTimerEvent&) noexcept {
  try {
    updater_->force_update();
  } catch (const std::exception& e) {
    ROS_ERROR_THROTTLE(10.0, "%s: /diagnostics update failed: %s", name_.c_str(), e.what());
  } catch (...) {
    ROS_ERROR_THROTTLE(10.0, "%s: /diagnostics update failed", name_.c_str());
  }
}

void Health::run(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const auto now = InputReport::Clock::now();
  const double window_s = std::chrono::duration<double>(now - last_).count();
  last_ = now;
  stat.summary(Status::OK, "");
  stat.add("window (s)", fixed(window_s));
  inputs_.report(guard_.inputs().snapshot(), guard_.drops().snapshot(), now, stat);
  for (const Report& r : reports_) r(window_s, config_, stat);
  okMessage(stat, "OK");
}

}  // namespace uav_fusion_nav
