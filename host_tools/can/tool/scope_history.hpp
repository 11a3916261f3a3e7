#pragma once
// The scope's memory of the telemetry: the latest kScopeHistory samples in a ring (a long session
// does not grow), each numbered from 1 on, so that the page asks for "the rows after N" and gets
// what it has not seen, or learns how many fell out of the ring before it asked.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "host_tools/can/tool/param_names.hpp"
#include "host_tools/can/tool/telemetry_assembler.hpp"

namespace comanip::can_tool {

// 2^15 samples: 5.5 min at 100 Hz, 82 s at 400 Hz; 2.9 MB (sizeof(ScopeRow) = 88 bytes on x86-64).
inline constexpr std::size_t kScopeHistory = 32768;
// At most this many rows per reply (a page that was hidden for a while catches up in a few polls).
inline constexpr std::size_t kScopeRowsPerReply = 4000;

struct ScopeRow {
  double t_s = 0.0;  // host receive time, from the scope's first sample
  float beta = 0.0f;
  std::uint16_t law_status = 0;
  std::uint32_t lost_before = 0;
  std::array<float, kJoints> tau_s{}, tau_e{}, tau_d{}, eps{};
};

ScopeRow scope_row(const TelemetrySample& s, double t0_s);

class ScopeHistory {
 public:
  explicit ScopeHistory(std::size_t capacity = kScopeHistory) : rows_(capacity) {}
  void push(const ScopeRow& r);
  std::uint64_t last() const { return count_; }  // number of the newest row (0: none yet)
  std::uint64_t first() const { return count_ > rows_.size() ? count_ - rows_.size() + 1 : 1; }
  // The rows numbered after `after`, at most `max`, as a JSON array of arrays
  // [t, beta, law_status, lost_before, tau_s1, tau_e1, tau_d1, eps1, ..., eps4] (joints 1..4);
  // `*next` is the number of the last row given (`after` if none), `*skipped` how many rows after
  // `after` had already left the ring.
  std::string rows_json(std::uint64_t after, std::size_t max, std::uint64_t* next, std::uint64_t* skipped) const;

 private:
  std::vector<ScopeRow> rows_;
  std::uint64_t count_ = 0;
};

}  // namespace comanip::can_tool
