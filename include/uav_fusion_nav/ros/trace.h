// An opt-in wall-clock trace of the stack's callbacks, to see where a decision's time goes between
// the sensors and the command (bench/pipeline_trace.py reads it). Off unless the environment names
// a directory, UFN_TRACE_DIR=DIR: then each process appends one line per event to DIR/trace.PID,
//
//   <wall time, s since the epoch, ns resolution> <thread id> <who> <event> [<topic>]
//
// e.g. "1798049653.877745025 4803 /uav/policy in /uav/depth_features". Every InputGuard
// subscriber writes "in" and "out" around its callback (validation and the work); the sim writes
// "published" once a state is out, the safety filter "sending" as it publishes cmd_vel. The wall
// clock (CLOCK_REALTIME) is the same for every process on the machine, so the files of the sim and
// of the nodelet manager merge into one timeline. Off, an event costs one branch on a flag read
// once.
#pragma once

#include <string>

namespace uav_fusion_nav {
namespace trace {

/// Whether UFN_TRACE_DIR is set (read once per process).
bool enabled();

/// Appends "<wall_s> <tid> <who> <what>[ <topic>]" to this process's trace file (thread-safe,
/// flushed per line so that a killed process keeps what it wrote). No-op when !enabled().
void event(const std::string& who, const char* what, const std::string& topic = std::string());

}  // namespace trace
}  // namespace uav_fusion_nav
