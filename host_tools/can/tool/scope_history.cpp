#include "host_tools/can/tool/scope_history.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace comanip::can_tool {

ScopeRow scope_row(const TelemetrySample& s, double t0_s) {
  ScopeRow r;
  r.t_s = s.time_s - t0_s;
  r.beta = s.status.beta;
  r.law_status = s.status.law_status;
  r.lost_before = s.lost_before;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kJoints); ++j) {
    r.tau_s[j] = s.torques[j].tau_s;
    r.tau_e[j] = s.torques[j].tau_e;
    r.tau_d[j] = s.torques[j].tau_d;
    r.eps[j] = s.motion[j].eps;
  }
  return r;
}

void ScopeHistory::push(const ScopeRow& r) {
  rows_[count_ % rows_.size()] = r;
  ++count_;
}

std::string ScopeHistory::rows_json(std::uint64_t after, std::size_t max, std::uint64_t* next,
                                    std::uint64_t* skipped) const {
  // A page still open from an earlier scope asks for rows this one never had: from the start.
  if (after > count_) after = 0;
  const std::uint64_t from = std::max(after + 1, first());
  *skipped = from - std::min(from, after + 1);
  const std::uint64_t to = std::min<std::uint64_t>(count_, from - 1 + max);
  *next = std::max(after, to);
  std::string s = "[";
  for (std::uint64_t n = from; n <= to; ++n) {
    const ScopeRow& r = rows_[(n - 1) % rows_.size()];
    if (n != from) s += ',';
    // 0.1 ms in time; the torques' wire resolution is 1e-3 (i16 x 0.001), β's 2e-5: 6 significant
    // digits lose nothing of either.
    s += fmt::format("[{:.4f},{:.6g},{},{}", r.t_s, r.beta, r.law_status, r.lost_before);
    for (std::size_t j = 0; j < static_cast<std::size_t>(kJoints); ++j)
      s += fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g}", r.tau_s[j], r.tau_e[j], r.tau_d[j], r.eps[j]);
    s += ']';
  }
  s += ']';
  return s;
}

}  // namespace comanip::can_tool
