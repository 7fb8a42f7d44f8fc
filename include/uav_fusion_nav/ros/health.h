// Each nodelet's status on /diagnostics (diagnostic_updater), for operators: what arrives on each
// input (rate, staleness, drops by cause from the InputGuard) and what the nodelet did (decision
// time, safety interventions, model id). `Health` is the ROS part a nodelet creates in a few lines;
// the reports (InputReport, DecisionMonitor, SafetyMonitor) are pure and tested without a roscore.
// Updates run on a wall timer: in lockstep, sim time stands still while the stack waits.
#pragma once

#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/node_handle.h>
#include <ros/wall_timer.h>

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/ros/input_guard.h"

namespace uav_fusion_nav {

/// Thresholds of the statuses; private parameters `~diagnostics/<field>`.
struct HealthConfig {
  double period_s = 1.0;       //!< seconds (wall) between two statuses on /diagnostics
  double stale_after_s = 2.0;  //!< seconds (wall) without a valid message: a stream input is stale
  double min_rate_hz = 0.0;    //!< Hz; a stream input slower than this is WARN (0: no check)
  double max_rate_hz = 0.0;    //!< Hz; a stream input faster than this is WARN (0: no check)
  double max_time_ms = 100.0;  //!< ms; a decision or check slower than this is WARN (0: no check)
  std::string hardware_id;     //!< the status's hardware_id (empty: this machine's host name)

  /// Throws ConfigError naming the bad field.
  void validate() const;
};
/// Its thresholds, once (parameters ~diagnostics/KEY; a ConfigError names diagnostics.KEY). By
/// hand beside it: hardware_id, and max_rate_hz either 0 or at least min_rate_hz.
inline constexpr NumberField<HealthConfig> kHealthFields[] = {
    {"period_s", &HealthConfig::period_s, 0.05, 60.0, "s"},
    {"stale_after_s", &HealthConfig::stale_after_s, 0.01, 3600.0, "s"},
    {"min_rate_hz", &HealthConfig::min_rate_hz, 0.0, 1e6, "Hz"},
    {"max_rate_hz", &HealthConfig::max_rate_hz, 0.0, 1e6, "Hz"},
    {"max_time_ms", &HealthConfig::max_time_ms, 0.0, 1e6, "ms"},
};

/// What the silence of an input means.
enum class InputRole {
  kRequired,  //!< a stream the nodelet cannot work without: stale is ERROR
  kOptional,  //!< a stream it can do without: stale is WARN
  kEvent,     //!< sporadic (a goal, an episode status): counted, never stale
};

/// Samples (ms) of one window: count, mean, 99th percentile (nearest rank) and maximum. take()
/// summarises and starts a new window. Thread-safe.
class WindowStats {
 public:
  struct Summary {
    uint64_t n = 0;
    double mean = 0.0, p99 = 0.0, max = 0.0;
  };
  void add(double value);
  Summary take();

 private:
  static constexpr size_t kMaxSamples = 100000;  // a stuck reader must not grow it unbounded
  std::mutex mu_;
  std::vector<double> samples_;
};

/// The inputs part of a status, from the InputGuard's counters: per topic the valid-message rate
/// over the window, total received, seconds since the last valid message, the wall time spent
/// handling a message (mean over the window and since start, max since start) and drops by cause.
/// Levels: a required stream stale ERROR; an optional one stale, a stream outside the rate range or
/// drops within the window WARN. Keeps the previous snapshot to measure the window.
class InputReport {
 public:
  using Clock = InputCounter::Clock;

  explicit InputReport(HealthConfig config) : config_(std::move(config)) {}
  /// Topics not named here are required streams.
  void setRole(const std::string& topic, InputRole role) { roles_[topic] = role; }
  /// Adds the keys and merges the level of `inputs` and `drops` at time `now`; the window is the
  /// time since the previous call (or since the first subscription).
  void report(const InputCounter::Inputs& inputs, const DropCounter::Counts& drops,
              Clock::time_point now, diagnostic_updater::DiagnosticStatusWrapper& stat);

 private:
  HealthConfig config_;
  std::map<std::string, InputRole> roles_;
  InputCounter::Inputs prev_;
  DropCounter::Counts prev_drops_;
  Clock::time_point prev_t_;
  bool have_prev_ = false;
};

/// Decision nodelets: decisions, decision time (callback entry to command, ms) over the window,
/// zero commands sent by the watchdog and failed decisions. WARN on watchdog zeros or failures in
/// the window, or a decision slower than max_time_ms. Thread-safe.
class DecisionMonitor {
 public:
  /// One command published: a decision taking `total_ms`, or a watchdog zero (`stale`).
  void record(double total_ms, bool stale);
  /// A decider that threw or returned a non-finite command (zero velocity was sent).
  void recordFailure();
  void report(double window_s, const HealthConfig& c,
              diagnostic_updater::DiagnosticStatusWrapper& stat);

 private:
  std::mutex mu_;
  WindowStats time_ms_;
  uint64_t decisions_ = 0, stale_ = 0, failures_ = 0;
  uint64_t window_decisions_ = 0, window_stale_ = 0, window_failures_ = 0;
};

/// The safety filter: commands by action (SafetyStatus PASSED, MODIFIED, STOPPED, STALE, BYPASS),
/// interventions (MODIFIED + STOPPED + STALE) and check time over the window. WARN on STALE or
/// BYPASS in the window (the UAV is stopped, or commands go unchecked) or a check slower than
/// max_time_ms. Thread-safe.
class SafetyMonitor {
 public:
  static constexpr int kActions = 5;  //!< SafetyStatus action values 0..4
  /// Names of the actions, as in SafetyStatus.msg.
  static const char* actionName(int action);
  /// One command answered with `action` after `check_ms`.
  void record(int action, double check_ms);
  void report(double window_s, const HealthConfig& c,
              diagnostic_updater::DiagnosticStatusWrapper& stat);

 private:
  std::mutex mu_;
  WindowStats check_ms_;
  std::array<uint64_t, kActions> total_{}, window_{};
};

/// One nodelet's status on /diagnostics, named "<nodelet name>: <title>", updated every
/// `~diagnostics/period_s` of wall time: the inputs of `guard` (InputReport) and then each report
/// added. Construct in onInit after subscribing, add reports, start(). An invalid
/// `~diagnostics/*` parameter stops the nodelet (logged with the parameter's name). Declare it
/// after the guard and whatever its reports read.
class Health {
 public:
  /// Keys and level of one part of the status; window_s is the wall time since the last update.
  using Report = std::function<void(double window_s, const HealthConfig& config,
                                    diagnostic_updater::DiagnosticStatusWrapper& stat)>;

  Health(const std::string& nodelet_name, const std::string& title, ros::NodeHandle& nh,
         ros::NodeHandle& pnh, const InputGuard& guard);
  /// `topic` as subscribed (resolved against the nodelet's node handle).
  void setRole(const std::string& topic, InputRole role);
  void addReport(Report r) { reports_.push_back(std::move(r)); }
  /// Starts the wall timer; call once the reports' state is set up.
  void start();
  const HealthConfig& config() const { return config_; }

 private:
  void onTimer(const ros::WallTimerEvent&) noexcept;
  void run(diagnostic_updater::DiagnosticStatusWrapper& stat);

  std::string name_;
  ros::NodeHandle nh_;
  const InputGuard& guard_;
  HealthConfig config_;
  InputReport inputs_;
  std::vector<Report> reports_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  InputReport::Clock::time_point last_;
  ros::WallTimer timer_;
};

}  // namespace uav_fusion_nav
