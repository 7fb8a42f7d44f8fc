// What every subscriber of every nodelet shares: each message is validated by its type's validator
// (validation.h) and handed on, or dropped with a throttled error that names the topic and the
// defect, and counted per topic and cause (DropCounter, for /diagnostics). Whatever still throws
// inside a callback is caught, logged and counted the same way, so no exception reaches the nodelet
// manager. InputCounter counts what arrives per topic (rates and staleness for /diagnostics, see
// health.h). TimeJumpDetector tells a nodelet when ROS time has run backwards (a looping bag).
#pragma once

#include <ros/node_handle.h>
#include <ros/subscriber.h>
#include <ros/time.h>
#include <ros/transport_hints.h>

#include <boost/function.hpp>
#include <boost/shared_ptr.hpp>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "uav_fusion_nav/ros/trace.h"
#include "uav_fusion_nav/ros/validation.h"

namespace uav_fusion_nav {

namespace detail {
/// Keeps a parameter out of template argument deduction (std::type_identity in C++20).
template <typename T>
struct NonDeduced {
  using type = T;
};
}  // namespace detail

/// Messages dropped, per topic and per cause. Thread-safe.
class DropCounter {
 public:
  using Counts = std::map<std::string, std::map<std::string, uint64_t>>;  //!< topic -> cause -> n

  void add(const std::string& topic, const std::string& cause);
  uint64_t count(const std::string& topic, const std::string& cause) const;
  /// All causes of one topic.
  uint64_t total(const std::string& topic) const;
  Counts snapshot() const;

 private:
  mutable std::mutex mu_;
  Counts counts_;
};

/// Messages received per subscribed topic: how many, how many passed validation, when (wall
/// clock: sim time may stand still) the last valid one came, and the wall time the nodelet spent
/// handling them (its callback: validation and the work). Thread-safe.
class InputCounter {
 public:
  using Clock = std::chrono::steady_clock;
  struct Input {
    uint64_t received = 0;         //!< messages that arrived
    uint64_t valid = 0;            //!< of which passed their validator
    Clock::time_point since;       //!< when the topic was subscribed
    Clock::time_point last_valid;  //!< the newest valid message (meaningless while valid == 0)
    double handled_ms = 0.0;       //!< wall time in the callback, all messages (ms)
    double handled_max_ms = 0.0;   //!< the longest callback (ms)
  };
  using Inputs = std::map<std::string, Input>;  //!< topic -> counts

  /// Starts counting `topic` (at subscription: its silence counts from `t`).
  void add(const std::string& topic, Clock::time_point t = Clock::now());
  /// One message on `topic` arrived at `t`, `valid` if it passed its validator.
  void received(const std::string& topic, bool valid, Clock::time_point t = Clock::now());
  /// One message on `topic` took `ms` of wall time to handle (after received()).
  void handled(const std::string& topic, double ms);
  Inputs snapshot() const;

 private:
  mutable std::mutex mu_;
  Inputs inputs_;
};

class InputGuard {
 public:
  template <typename M>
  using Check = std::function<validation::Result(const M&)>;
  template <typename M>
  using Callback = std::function<void(const boost::shared_ptr<const M>&)>;

  /// `owner` prefixes the log lines (the nodelet's name); one report per topic and cause at most
  /// every `log_period_s` (wall time: sim time may stand still), saying how many were suppressed.
  explicit InputGuard(std::string owner = "", double log_period_s = 5.0)
      : owner_(std::move(owner)),
        log_period_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(log_period_s))) {}
  void setOwner(std::string owner) { owner_ = std::move(owner); }

  /// Subscribes `topic`: each message goes through `check`; a usable one to `on_valid`, a refused
  /// one is logged, counted and passed to `on_refused` if given (e.g. to send a zero command).
  template <typename M>
  ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, uint32_t queue_size,
                            Check<M> check, Callback<M> on_valid,
                            Callback<M> on_refused = nullptr) {
    const std::string name = nh.resolveName(topic);
    inputs_.add(name);
    boost::function<void(const boost::shared_ptr<const M>&)> cb =
        [this, name, check = std::move(check), on_valid = std::move(on_valid),
         on_refused = std::move(on_refused)](const boost::shared_ptr<const M>& msg) {
          const Clock::time_point t0 = Clock::now();
          trace::event(owner_, "in", name);
          run(name, [&] {
            const validation::Result d = check(*msg);
            inputs_.received(name, !d, t0);
            if (d) {
              reject(name, *d);
              if (on_refused) on_refused(msg);
            } else {
              on_valid(msg);
            }
          });
          inputs_.handled(name,
                          std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          trace::event(owner_, "out", name);
        };
    // TCP_NODELAY: a control loop's messages are small and spaced by its round trip; they should
    // not wait on Nagle's algorithm for the ACK of the last one (no measurable change on loopback).
    return nh.subscribe<M>(topic, queue_size, cb, ros::VoidConstPtr(),
                           ros::TransportHints().tcpNoDelay());
  }

  /// The same with member functions: subscribe(nh, "odom", 10, check, &Nodelet::onOdom, this).
  template <typename M, typename T>
  ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, uint32_t queue_size,
                            typename detail::NonDeduced<Check<M>>::type check,
                            void (T::*on_valid)(const boost::shared_ptr<const M>&), T* obj,
                            void (T::*on_refused)(const boost::shared_ptr<const M>&) = nullptr) {
    Callback<M> refused;
    if (on_refused) refused = [obj, on_refused](const auto& msg) { (obj->*on_refused)(msg); };
    return subscribe<M>(
        nh, topic, queue_size, std::move(check),
        [obj, on_valid](const boost::shared_ptr<const M>& msg) { (obj->*on_valid)(msg); },
        std::move(refused));
  }

  /// Runs `f`; an exception escaping it is logged and counted as a drop on `topic` (cause
  /// "exception", the detail its what()).
  template <typename F>
  void run(const std::string& topic, F&& f) noexcept {
    try {
      f();
    } catch (const std::exception& e) {
      reject(topic, {validation::kException, e.what()});
    } catch (...) {
      reject(topic, {validation::kException, "unknown exception"});
    }
  }

  /// Logs (ERROR, or WARN with `error` false; throttled per topic and cause) and counts one
  /// message dropped from `topic`. Never throws.
  void reject(const std::string& topic, const validation::Defect& d, bool error = true) noexcept;

  const DropCounter& drops() const { return drops_; }
  /// What arrived on each subscribed topic (every subscribe() registers its topic).
  const InputCounter& inputs() const { return inputs_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct LogState {
    Clock::time_point last;
    uint64_t suppressed = 0;
  };

  std::string owner_;
  Clock::duration log_period_;
  DropCounter drops_;
  InputCounter inputs_;
  std::mutex log_mu_;
  std::map<std::pair<std::string, std::string>, LogState> log_;
};

/// Time running backwards: a stamp more than `reset_after_s` before the newest one seen (a bag
/// played with --loop, a restarted simulator). Smaller steps back are reordering between topics and
/// are not reported; the nodelets treat such messages as out of date.
class TimeJumpDetector {
 public:
  /// The default is 1 s: well above the reordering of one sensor step, well below a bag's length.
  explicit TimeJumpDetector(double reset_after_s = 1.0) : reset_after_s_(reset_after_s) {}

  /// Records `stamp`. True when it lies more than reset_after_s before the newest stamp seen; then
  /// `stamp` becomes the newest, `back_s` (if given) is how far time went back, and the caller
  /// resets its state.
  bool jumpedBack(const ros::Time& stamp, double* back_s = nullptr);
  /// Records a reading of the ROS clock. True when it lies more than reset_after_s before the
  /// newest reading (the clock itself went back: a bag looped, the sim restarted, perhaps while no
  /// message came); then `clock` becomes the newest reading. A clock behind the messages' stamps
  /// is not time gone back: /clock is a topic of its own and lags them (next).
  bool clockWentBack(const ros::Time& clock);
  /// The time to judge freshness by: the ROS clock, or the newest stamp seen where that is later.
  /// Under use_sim_time the clock reaches a node over its own connection and callback queue
  /// (roscpp's, without TCP_NODELAY), so it can lag the sensors' stamps by seconds of lockstep sim
  /// time, and before its first message it reads zero. Against such a clock fresh inputs looked
  /// seconds "in the future" (stale, time gone back: the UAV stopped, the flaky ROS-path tests of
  /// #12).
  ros::Time now() const;

 private:
  double reset_after_s_;
  ros::Time newest_;        // newest message stamp
  ros::Time newest_clock_;  // newest clock reading
};

/// True when `stamp` is more than `timeout_s` older, or newer, than `now`: a message from the
/// future (time went backwards since) is no fresher than an old one.
inline bool isStale(const ros::Time& now, const ros::Time& stamp, double timeout_s) {
  const double age = (now - stamp).toSec();
  return age > timeout_s || age < -timeout_s;
}

}  // namespace uav_fusion_nav
