#include "uav_fusion_nav/ros/trace.h"

#include <ros/console.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace uav_fusion_nav {
namespace trace {
namespace {

struct Sink {
  std::mutex mu;
  FILE* file = nullptr;

  Sink() {
    const char* dir = std::getenv("UFN_TRACE_DIR");
    if (dir == nullptr || *dir == '\0') return;
    const std::string path = std::string(dir) + "/trace." + std::to_string(getpid());
    file = std::fopen(path.c_str(), "a");
    if (file == nullptr)
      ROS_ERROR("trace: UFN_TRACE_DIR is set but %s cannot be opened; no trace", path.c_str());
    else
      ROS_INFO("trace: writing callback events to %s", path.c_str());
  }
  ~Sink() {
    if (file != nullptr) std::fclose(file);
  }
};

Sink& sink() {
  static Sink s;
  return s;
}

}  // namespace

bool enabled() {
  static const bool on = sink().file != nullptr;
  return on;
}

void event(const std::string& who, const char* what, const std::string& topic) {
  if (!enabled()) return;
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const long tid = syscall(SYS_gettid);
  Sink& s = sink();
  std::lock_guard<std::mutex> lock(s.mu);
  std::fprintf(s.file, "%ld.%09ld %ld %s %s%s%s\n", static_cast<long>(ts.tv_sec), ts.tv_nsec, tid,
               who.c_str(), what, topic.empty() ? "" : " ", topic.c_str());
  std::fflush(s.file);
}

}  // namespace trace
}  // namespace uav_fusion_nav
