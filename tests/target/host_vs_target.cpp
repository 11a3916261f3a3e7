// The host build of the law against the emulated board (ctest target_emulated_board_matches_host).
//
//   comanip_host_vs_target USART1_LOG
//
// Runs the law, as the host build compiles it, on the emulated board's input sequence
// (board/qemu_netduinoplus2/synthetic_inputs.hpp: integer arithmetic, so both sides get identical
// samples), with the same bring-up (reference parameter set, encoders referenced at the reference
// pose on sample 0), and compares the records the image printed on USART1
// (board/qemu_netduinoplus2/output_record.hpp): every step's status and duties ("D" lines), every
// tenth step's full record ("T" lines), and the FNV-1a hash over all words of all steps ("END").
//
// Tolerance (per word, |host − target| ≤ abs + rel · max(|host|, |target|)):
//   tick, status                   exact
//   duties                         abs 2e-6               (a 20 kHz TIM1 PWM count is 2.4e-4)
//   q, q̇                           abs 1e-6, rel 1e-5
//   torques, tip force             abs 2e-5, rel 1e-4
//   wrenches, bus V, currents, β   abs 1e-6, rel 1e-5
// Host and target are not expected to agree bit for bit (docs/target-benchmarks.md): the Cortex-M4F build
// contracts a·b + c into VFMA (-ffp-contract=fast, GCC's default), newlib's sinf/cosf/expf are not
// glibc's, and Eigen vectorises the host's small products (SSE) in a different summation order.
// The program prints how many words agree exactly and the largest differences per kind, and
// fails on any word out of tolerance, a missing step, or an image that did not finish cleanly.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "board/qemu_netduinoplus2/output_record.hpp"
#include "board/qemu_netduinoplus2/synthetic_inputs.hpp"
#include "firmware/law/rcm_law.hpp"

namespace {

namespace em = comanip::board::emulated;
using comanip::law::RcmLaw;
using em::FieldKind;

struct Tolerance {
  double abs, rel;
};

Tolerance tolerance(FieldKind k) {
  switch (k) {
    case FieldKind::kExact: return {0.0, 0.0};
    case FieldKind::kDuty: return {2e-6, 0.0};
    case FieldKind::kJointState: return {1e-6, 1e-5};
    case FieldKind::kTorque: return {2e-5, 1e-4};
    case FieldKind::kWrench: return {1e-6, 1e-5};
    case FieldKind::kMeasured: return {1e-6, 1e-5};
  }
  return {0.0, 0.0};
}

const char* kind_name(FieldKind k) {
  switch (k) {
    case FieldKind::kExact: return "tick/status";
    case FieldKind::kDuty: return "duties";
    case FieldKind::kJointState: return "q, qd";
    case FieldKind::kTorque: return "torques";
    case FieldKind::kWrench: return "wrenches";
    case FieldKind::kMeasured: return "bus V, currents, beta";
  }
  return "?";
}

struct TargetLog {
  std::map<std::uint32_t, std::array<std::uint32_t, 5>> d;  // status, duty0..3
  std::map<std::uint32_t, em::Record> t;
  bool has_end = false;
  std::uint32_t end_steps = 0, end_hash = 0, end_overruns = 0, end_dropped = 0;
  int bad_lines = 0;
};

bool parse_hex(const std::string& s, std::uint32_t& out) {
  if (s.empty() || s.size() > 8) return false;
  char* end = nullptr;
  const unsigned long v = std::strtoul(s.c_str(), &end, 16);
  if (end == nullptr || *end != '\0') return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

TargetLog read_log(std::istream& in) {
  TargetLog log;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "D" || tag == "T") {
      std::uint32_t k = 0;
      ls >> k;
      std::vector<std::uint32_t> words;
      std::string w;
      bool ok = static_cast<bool>(ls);
      while (ok && ls >> w) {
        std::uint32_t v = 0;
        ok = parse_hex(w, v);
        words.push_back(v);
      }
      if (tag == "D" && ok && words.size() == 5) {
        log.d[k] = {words[0], words[1], words[2], words[3], words[4]};
      } else if (tag == "T" && ok && words.size() == em::kRecordWords) {
        em::Record r{};
        for (std::size_t i = 0; i < r.size(); ++i) r[i] = words[i];
        log.t[k] = r;
      } else {
        ++log.bad_lines;
      }
    } else if (tag == "END") {
      unsigned long steps = 0, hash = 0, overruns = 0, dropped = 0;
      if (std::sscanf(line.c_str(), "END steps=%lu hash=%lx overruns=%lu dropped=%lu", &steps, &hash,
                      &overruns, &dropped) == 4) {
        log.has_end = true;
        log.end_steps = static_cast<std::uint32_t>(steps);
        log.end_hash = static_cast<std::uint32_t>(hash);
        log.end_overruns = static_cast<std::uint32_t>(overruns);
        log.end_dropped = static_cast<std::uint32_t>(dropped);
      } else {
        ++log.bad_lines;
      }
    }
  }
  return log;
}

struct KindStats {
  std::size_t words = 0, identical = 0, out_of_tolerance = 0;
  double max_abs = 0.0, max_rel = 0.0;
  std::string worst;  // field and step of the largest normalised difference
  double worst_ratio = -1.0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s USART1_LOG\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 2;
  }
  const TargetLog log = read_log(in);
  bool ok = true;
  if (!log.has_end) {
    std::printf("FAIL: no END line: the image did not finish its run\n");
    return 1;
  }
  if (log.end_overruns != 0 || log.end_dropped != 0 || log.bad_lines != 0) {
    std::printf("FAIL: overruns %u, dropped characters %u, unreadable lines %d\n", log.end_overruns,
                log.end_dropped, log.bad_lines);
    ok = false;
  }
  const std::uint32_t n = log.end_steps;
  if (n == 0 || log.d.size() != n) {
    std::printf("FAIL: %u steps announced, %zu D lines\n", n, log.d.size());
    return 1;
  }

  // The host run.
  auto law = std::make_unique<RcmLaw>();
  if (law->stage(comanip::law::reference_rcm_params()) || !law->commit()) {
    std::printf("FAIL: the host refused the reference parameter set\n");
    return 1;
  }
  const auto& q0 = em::kReferencePose;
  law->reset(em::synthetic_sample(0), RcmLaw::JointVector(q0[0], q0[1], q0[2], q0[3]));

  std::array<KindStats, 6> stats{};
  std::uint32_t hash = em::kFnvOffset;
  std::uint32_t status_or = 0;
  std::size_t records_compared = 0;
  auto compare_word = [&](std::size_t field, std::uint32_t host, std::uint32_t target, std::uint32_t k) {
    const em::Field& f = em::kFields[field];
    KindStats& st = stats[static_cast<std::size_t>(f.kind)];
    ++st.words;
    if (host == target) {
      ++st.identical;
      return;
    }
    double diff = 0.0, scale = 0.0;
    bool in_tolerance = false;
    const Tolerance tol = tolerance(f.kind);
    if (f.kind == FieldKind::kExact) {
      diff = std::fabs(static_cast<double>(host) - static_cast<double>(target));
    } else {
      const double a = static_cast<double>(em::bits_float(host));
      const double b = static_cast<double>(em::bits_float(target));
      diff = std::fabs(a - b);
      scale = std::fmax(std::fabs(a), std::fabs(b));
      in_tolerance = diff <= tol.abs + tol.rel * scale;  // false for NaN
      st.max_rel = std::fmax(st.max_rel, scale > 0.0 ? diff / scale : 0.0);
    }
    st.max_abs = std::fmax(st.max_abs, diff);
    const double bound = tol.abs + tol.rel * scale;
    const double ratio = bound > 0.0 ? diff / bound : 1e300;
    if (ratio > st.worst_ratio) {
      st.worst_ratio = ratio;
      char text[160];
      if (f.kind == FieldKind::kExact) {
        std::snprintf(text, sizeof text, "%s at step %u: host 0x%08x, target 0x%08x", f.name, k, host,
                      target);
      } else {
        std::snprintf(text, sizeof text, "%s at step %u: host %.9g, target %.9g", f.name, k,
                      static_cast<double>(em::bits_float(host)),
                      static_cast<double>(em::bits_float(target)));
      }
      st.worst = text;
    }
    if (!in_tolerance) {
      ++st.out_of_tolerance;
      ok = false;
    }
  };

  for (std::uint32_t k = 1; k <= n; ++k) {
    const RcmLaw::Out out = law->step(em::synthetic_sample(k));
    const em::Record host = em::record_words(out);
    hash = em::fnv1a(hash, host);
    status_or |= out.telemetry.status;
    const auto d = log.d.find(k);
    if (d == log.d.end()) {
      std::printf("FAIL: no D line for step %u\n", k);
      return 1;
    }
    compare_word(5, host[5], d->second[0], k);
    for (std::size_t j = 0; j < 4; ++j) compare_word(j, host[j], d->second[1 + j], k);
    const auto t = log.t.find(k);
    if (t != log.t.end()) {
      ++records_compared;
      for (std::size_t i = 0; i < em::kRecordWords; ++i) {
        if (i == 5 || i < 4) continue;  // compared from the D line already
        compare_word(i, host[i], t->second[i], k);
      }
    } else if (k % em::kFullRecordEvery == 0 || k == n) {
      std::printf("FAIL: no T line for step %u\n", k);
      ok = false;
    }
  }

  std::printf("host vs emulated target: %u steps; status and duties of every step, the whole %zu-word "
              "record of %zu steps\n",
              n, em::kRecordWords, records_compared);
  std::printf("status bits seen over the run: 0x%03x\n", status_or);
  std::size_t words = 0, identical = 0;
  for (std::size_t kind = 0; kind < stats.size(); ++kind) {
    const KindStats& st = stats[kind];
    if (st.words == 0) continue;
    words += st.words;
    identical += st.identical;
    const Tolerance tol = tolerance(static_cast<FieldKind>(kind));
    std::printf("  %-22s %6zu words, %6zu bit-identical, max |diff| %.3g (rel %.3g), tolerance %.0e + %.0e rel: %s\n",
                kind_name(static_cast<FieldKind>(kind)), st.words, st.identical, st.max_abs, st.max_rel,
                tol.abs, tol.rel, st.out_of_tolerance == 0 ? "ok" : "OUT OF TOLERANCE");
    if (!st.worst.empty() && kind != static_cast<std::size_t>(FieldKind::kExact)) {
      std::printf("      largest against its tolerance (%.0f %% of it): %s\n", 100.0 * st.worst_ratio,
                  st.worst.c_str());
    } else if (!st.worst.empty()) {
      std::printf("      first mismatch: %s\n", st.worst.c_str());
    }
  }
  std::printf("  %zu of %zu compared words bit-identical (%.1f %%)\n", identical, words,
              100.0 * static_cast<double>(identical) / static_cast<double>(words));
  std::printf("hash over all %u steps x %zu words: host %08x, target %08x: %s\n", n, em::kRecordWords, hash,
              log.end_hash, hash == log.end_hash ? "bit-exact" : "not bit-exact (compared within tolerance)");
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
