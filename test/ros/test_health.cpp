// The pure parts of the /diagnostics statuses (health.h), without a roscore: window statistics,
// the inputs report (rates, staleness by role, drops by cause), the decision and safety monitors'
// keys and levels, and the thresholds' validation.
#include <diagnostic_msgs/DiagnosticStatus.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "../core/field_table_checks.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/ros/health.h"

namespace uav_fusion_nav {
namespace {

using diagnostic_msgs::DiagnosticStatus;
using diagnostic_updater::DiagnosticStatusWrapper;
using Clock = InputCounter::Clock;
using std::chrono::milliseconds;

/// The value of `key` in `s`, or "<absent>".
std::string value(const DiagnosticStatusWrapper& s, const std::string& key) {
  for (const auto& kv : s.values) {
    if (kv.key == key) return kv.value;
  }
  return "<absent>";
}

DiagnosticStatusWrapper fresh() {
  DiagnosticStatusWrapper s;
  s.summary(DiagnosticStatus::OK, "");
  return s;
}

TEST(WindowStats, MeanP99MaxThenANewWindow) {
  WindowStats w;
  for (int i = 100; i >= 1; --i) w.add(i);
  const WindowStats::Summary s = w.take();
  EXPECT_EQ(s.n, 100u);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_DOUBLE_EQ(s.p99, 99.0);  // nearest rank: the 99th of 100
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_EQ(w.take().n, 0u);
  w.add(3.0);
  const WindowStats::Summary one = w.take();
  EXPECT_DOUBLE_EQ(one.p99, 3.0);
  EXPECT_DOUBLE_EQ(one.max, 3.0);
}

TEST(InputCounter, CountsReceivedAndValidFromSubscription) {
  InputCounter c;
  const Clock::time_point t0 = Clock::now();
  c.add("/uav/odom", t0);
  c.received("/uav/odom", true, t0 + milliseconds(10));
  c.received("/uav/odom", false, t0 + milliseconds(20));
  const auto s = c.snapshot();
  ASSERT_EQ(s.size(), 1u);
  const InputCounter::Input& in = s.at("/uav/odom");
  EXPECT_EQ(in.received, 2u);
  EXPECT_EQ(in.valid, 1u);
  EXPECT_EQ(in.since, t0);
  EXPECT_EQ(in.last_valid, t0 + milliseconds(10));  // the invalid one does not refresh it
}

class InputReportTest : public ::testing::Test {
 protected:
  InputReportTest() : report_(config()) {
    counter_.add(kCloud, t0_);
    counter_.add(kGoal, t0_);
    counter_.add(kCmd, t0_);
    report_.setRole(kGoal, InputRole::kEvent);
    report_.setRole(kCmd, InputRole::kOptional);
  }
  static HealthConfig config() {
    HealthConfig c;
    c.stale_after_s = 0.5;
    c.min_rate_hz = 5.0;
    return c;
  }
  /// Ten valid clouds and commands in the second after `from`.
  void stream(Clock::time_point from) {
    for (int i = 1; i <= 10; ++i) {
      counter_.received(kCloud, true, from + milliseconds(100 * i - 50));
      counter_.received(kCmd, true, from + milliseconds(100 * i - 50));
    }
  }
  DiagnosticStatusWrapper at(Clock::time_point t) {
    DiagnosticStatusWrapper s = fresh();
    report_.report(counter_.snapshot(), drops_.snapshot(), t, s);
    return s;
  }

  static constexpr const char* kCloud = "/uav/velodyne_points";
  static constexpr const char* kGoal = "/uav/goal";
  static constexpr const char* kCmd = "/uav/cmd_vel";
  const Clock::time_point t0_ = Clock::now();
  InputCounter counter_;
  DropCounter drops_;
  InputReport report_;
};

TEST_F(InputReportTest, StreamsAtRateAreOkAndEventsAreNeverStale) {
  stream(t0_);
  DiagnosticStatusWrapper s = at(t0_ + milliseconds(1000));
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  EXPECT_EQ(value(s, "/uav/velodyne_points: rate (Hz)"), "10.00");
  EXPECT_EQ(value(s, "/uav/velodyne_points: received"), "10");
  EXPECT_EQ(value(s, "/uav/velodyne_points: last valid (s ago)"), "0.05");
  EXPECT_EQ(value(s, "/uav/velodyne_points: dropped"), "0");
  EXPECT_EQ(value(s, "/uav/goal: last valid (s ago)"), "never");  // an event: not stale
  // The next window measures only its own messages.
  stream(t0_ + milliseconds(1000));
  stream(t0_ + milliseconds(1000));
  s = at(t0_ + milliseconds(2000));
  EXPECT_EQ(value(s, "/uav/velodyne_points: rate (Hz)"), "20.00");
  EXPECT_EQ(value(s, "/uav/velodyne_points: received"), "30");
}

/// Handling time: the mean over the window's messages and since start, the max since start.
TEST_F(InputReportTest, HandlingTimeIsPerMessageInTheWindowAndSinceStart) {
  EXPECT_EQ(value(at(t0_), "/uav/velodyne_points: handling time mean (ms)"), "n/a");
  for (int i = 1; i <= 4; ++i) {
    counter_.received(kCloud, true, t0_ + milliseconds(100 * i));
    counter_.handled(kCloud, 1.0 * i);  // 1, 2, 3, 4 ms
  }
  DiagnosticStatusWrapper s = at(t0_ + milliseconds(500));
  EXPECT_EQ(value(s, "/uav/velodyne_points: handling time mean (ms)"), "2.500");
  EXPECT_EQ(value(s, "/uav/velodyne_points: handling time mean since start (ms)"), "2.500");
  EXPECT_EQ(value(s, "/uav/velodyne_points: handling time max since start (ms)"), "4.000");
  counter_.received(kCloud, true, t0_ + milliseconds(600));
  counter_.handled(kCloud, 0.5);
  s = at(t0_ + milliseconds(700));
  EXPECT_EQ(value(s, "/uav/velodyne_points: handling time mean (ms)"), "0.500");  // this window
  EXPECT_EQ(value(s, "/uav/velodyne_points: handling time mean since start (ms)"), "2.100");
  EXPECT_EQ(value(s, "/uav/velodyne_points: handling time max since start (ms)"), "4.000");
}

TEST_F(InputReportTest, ARequiredStreamGoneSilentIsAnErrorAnOptionalOneAWarning) {
  stream(t0_);
  at(t0_ + milliseconds(1000));
  DiagnosticStatusWrapper s = at(t0_ + milliseconds(1650));  // 0.7 s since the last message
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR);
  // The error first, then the warning.
  EXPECT_EQ(s.message.find("no valid message on /uav/velodyne_points for 0.7 s (stale)"), 0u)
      << s.message;
  EXPECT_NE(s.message.find("/uav/cmd_vel"), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find("/uav/goal"), std::string::npos) << s.message;

  InputReport optional_only(config());
  optional_only.setRole(kCloud, InputRole::kOptional);
  optional_only.setRole(kGoal, InputRole::kEvent);
  optional_only.setRole(kCmd, InputRole::kOptional);
  DiagnosticStatusWrapper w = fresh();
  optional_only.report(counter_.snapshot(), drops_.snapshot(), t0_ + milliseconds(1600), w);
  EXPECT_EQ(w.level, DiagnosticStatus::WARN) << w.message;
}

TEST_F(InputReportTest, NeverReceivedIsStaleOnlyAfterTheTimeout) {
  EXPECT_EQ(at(t0_ + milliseconds(400)).level, DiagnosticStatus::OK);
  const DiagnosticStatusWrapper s = at(t0_ + milliseconds(900));
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR);
  EXPECT_NE(s.message.find("no valid message on /uav/velodyne_points yet"), std::string::npos)
      << s.message;
}

TEST_F(InputReportTest, ASlowStreamIsAWarning) {
  at(t0_);
  for (int i = 1; i <= 3; ++i) {
    counter_.received(kCloud, true, t0_ + milliseconds(300 * i));
    counter_.received(kCmd, true, t0_ + milliseconds(300 * i));
  }
  const DiagnosticStatusWrapper s = at(t0_ + milliseconds(1000));
  EXPECT_EQ(s.level, DiagnosticStatus::WARN) << s.message;
  EXPECT_NE(s.message.find("/uav/velodyne_points at 3.0 Hz, below 5.0 Hz"), std::string::npos)
      << s.message;
}

TEST_F(InputReportTest, DropsAreCountedByCauseAndWarnOnlyInTheirWindow) {
  stream(t0_);
  drops_.add(kCloud, "missing_field");
  drops_.add(kCloud, "missing_field");
  drops_.add(kCloud, "stamp");
  drops_.add("", "exception");  // counted on no subscribed topic: still reported
  DiagnosticStatusWrapper s = at(t0_ + milliseconds(1000));
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_NE(s.message.find("dropped 2 on /uav/velodyne_points (missing_field)"), std::string::npos)
      << s.message;
  EXPECT_NE(s.message.find("dropped 1 on /uav/velodyne_points (stamp)"), std::string::npos);
  EXPECT_EQ(value(s, "/uav/velodyne_points: dropped (missing_field)"), "2");
  EXPECT_EQ(value(s, "/uav/velodyne_points: dropped (stamp)"), "1");
  EXPECT_EQ(value(s, "/uav/velodyne_points: dropped"), "3");
  EXPECT_EQ(value(s, ": dropped (exception)"), "1");
  // No new drop: back to OK, the totals stay.
  stream(t0_ + milliseconds(1000));
  s = at(t0_ + milliseconds(2000));
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  EXPECT_EQ(value(s, "/uav/velodyne_points: dropped (missing_field)"), "2");
  drops_.add(kCloud, "missing_field");
  stream(t0_ + milliseconds(2000));
  s = at(t0_ + milliseconds(3000));
  EXPECT_NE(s.message.find("dropped 1 on /uav/velodyne_points (missing_field)"), std::string::npos)
      << s.message;
}

TEST(DecisionMonitor, TimesCountsAndWarnings) {
  DecisionMonitor m;
  HealthConfig c;
  c.max_time_ms = 50.0;
  for (int i = 1; i <= 10; ++i) m.record(i, false);
  DiagnosticStatusWrapper s = fresh();
  m.report(1.0, c, s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK);
  EXPECT_EQ(s.message, "deciding at 10.0 Hz");
  EXPECT_EQ(value(s, "decisions"), "10");
  EXPECT_EQ(value(s, "decision rate (Hz)"), "10.00");
  EXPECT_EQ(value(s, "decision time mean (ms)"), "5.500");
  EXPECT_EQ(value(s, "decision time p99 (ms)"), "10.000");
  EXPECT_EQ(value(s, "decision time max (ms)"), "10.000");

  m.record(0.0, true);  // a watchdog zero: not a decision, no time
  m.recordFailure();
  m.record(80.0, false);
  s = fresh();
  m.report(2.0, c, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_NE(s.message.find("inputs stale: 1 zero command(s) from the watchdog"), std::string::npos)
      << s.message;
  EXPECT_NE(s.message.find("1 failed decision(s)"), std::string::npos);
  EXPECT_NE(s.message.find("slow decision: 80.0 ms > 50.0 ms"), std::string::npos);
  EXPECT_EQ(value(s, "decisions"), "11");
  EXPECT_EQ(value(s, "decision rate (Hz)"), "0.50");
  EXPECT_EQ(value(s, "decision time max (ms)"), "80.000");
  EXPECT_EQ(value(s, "watchdog zero commands"), "1");
  EXPECT_EQ(value(s, "failed decisions"), "1");

  s = fresh();
  m.report(1.0, c, s);  // an empty window
  EXPECT_EQ(s.level, DiagnosticStatus::OK);
  EXPECT_EQ(value(s, "decision time mean (ms)"), "n/a");
  EXPECT_EQ(value(s, "watchdog zero commands"), "1");  // totals stay
}

TEST(SafetyMonitor, CountsByActionAndWarnsWhenStaleOrBypassed) {
  SafetyMonitor m;
  HealthConfig c;
  for (int a : {0, 0, 0, 1, 2}) m.record(a, 2.0);
  DiagnosticStatusWrapper s = fresh();
  m.report(1.0, c, s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK);
  EXPECT_EQ(s.message, "2 command(s) changed in the last 1.0 s");
  EXPECT_EQ(value(s, "commands PASSED"), "3");
  EXPECT_EQ(value(s, "commands MODIFIED"), "1");
  EXPECT_EQ(value(s, "commands STOPPED"), "1");
  EXPECT_EQ(value(s, "commands STALE"), "0");
  EXPECT_EQ(value(s, "commands BYPASS"), "0");
  EXPECT_EQ(value(s, "commands"), "5");
  EXPECT_EQ(value(s, "interventions"), "2");
  EXPECT_EQ(value(s, "check time max (ms)"), "2.000");

  m.record(3, 0.1);
  s = fresh();
  m.report(1.0, c, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_NE(s.message.find("odom or cloud stale"), std::string::npos) << s.message;
  EXPECT_EQ(value(s, "interventions"), "3");
  EXPECT_EQ(value(s, "interventions in window"), "1");

  m.record(4, 0.1);
  s = fresh();
  m.report(1.0, c, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_NE(s.message.find("pass-through"), std::string::npos) << s.message;

  m.record(0, 0.1);
  s = fresh();
  m.report(1.0, c, s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK);
  EXPECT_EQ(s.message, "commands passed unchanged");
  EXPECT_STREQ(SafetyMonitor::actionName(7), "UNKNOWN");
}

TEST(HealthConfig, ValidateNamesTheField) {
  HealthConfig c;
  EXPECT_NO_THROW(c.validate());
  c.period_s = 0.0;
  try {
    c.validate();
    FAIL() << "period_s 0 accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "diagnostics.period_s");
  }
  c = HealthConfig{};
  c.min_rate_hz = 10.0;
  c.max_rate_hz = 5.0;
  try {
    c.validate();
    FAIL() << "max_rate_hz < min_rate_hz accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "diagnostics.max_rate_hz");
  }
}

TEST(HealthConfig, Table) {
  using H = HealthConfig;
  testing::expectTable(kHealthFields,
                       {{"period_s", &H::period_s, 0.05, 60.0},
                        {"stale_after_s", &H::stale_after_s, 0.01, 3600.0},
                        {"min_rate_hz", &H::min_rate_hz, 0.0, 1e6},
                        {"max_rate_hz", &H::max_rate_hz, 0.0, 1e6},
                        {"max_time_ms", &H::max_time_ms, 0.0, 1e6}},
                       "diagnostics.");
}

}  // namespace
}  // namespace uav_fusion_nav
