// Shared helpers of the libFuzzer targets: a per-process scratch directory for the parsers that
// read files, and the exception policy. A parser may refuse any input with a ConfigError (or the
// YAML / JSON exception it documents); every other exception escapes, and libFuzzer reports it as
// a crash (a parser whose error does not name the field breaks the "errors name the field" rule).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace uav_fusion_nav {
namespace fuzz {

/// Reads an input front to back: little-endian integers, length-prefixed strings, then the rest
/// as bytes; zeros once the input is used up. fuzz/make_seeds.py writes the same format.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : p_(data), end_(data + size) {}
  uint8_t u8() { return p_ < end_ ? *p_++ : 0; }
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(u8()) << (8 * i);
    return v;
  }
  /// A string of at most `max_len` bytes (its length byte is taken modulo max_len + 1).
  std::string str(size_t max_len) {
    const size_t n = std::min<size_t>(u8() % (max_len + 1), static_cast<size_t>(end_ - p_));
    std::string s(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return s;
  }
  std::vector<uint8_t> rest() {
    std::vector<uint8_t> v(p_, end_);
    p_ = end_;
    return v;
  }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
};

/// Bits of the first byte of the message inputs.
enum Flags : uint8_t {
  kEmptyFrame = 1,  //!< frame_id ""
  kZeroStamp = 2,   //!< stamp 0
  kBigEndian = 4,   //!< is_bigendian
  kFitData = 8,     //!< data truncated or zero-padded to the size the layout implies (<= 1 MiB)
};

/// `data` resized to `want` bytes when kFitData is set and `want` is at most 1 MiB.
inline void fitData(uint8_t flags, uint64_t want, std::vector<uint8_t>* data) {
  if ((flags & kFitData) && want <= (1u << 20)) data->resize(want, 0);
}

/// A directory of this process (created on first use), e.g. /tmp/ufn_fuzz_<pid>.
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                              ("ufn_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `data` to `name` in the scratch directory and returns its path.
inline std::string writeScratch(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path p = scratchDir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

}  // namespace fuzz
}  // namespace uav_fusion_nav
