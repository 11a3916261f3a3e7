#include "sim_host/runner/run_metrics.hpp"

#include "sim_host/runner/band_rms.hpp"
#include "sim_host/runner/beta_change_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>

#include <fmt/format.h>

namespace comanip::sim {

namespace {
// Below this, a joint's mean surgeon torque (N·m or N) is within a few sensor counts of zero
// (a count is ~10 mN, through a ~0.1 m lever ~1 mN·m) and a ratio to it is noise.
constexpr double kResolvedTorque = 0.01;
// Below this q̇ RMS (rad/s, m/s) a joint is at rest: its growth ratio is not computed.
constexpr double kRestSpeed = 1e-4;

// Index range [a, b) of sorted times in [from, to).
std::pair<std::size_t, std::size_t> span(const std::vector<double>& t, double from, double to) {
  const auto a = std::lower_bound(t.begin(), t.end(), from);
  const auto b = std::lower_bound(a, t.end(), to);
  return {static_cast<std::size_t>(a - t.begin()), static_cast<std::size_t>(b - t.begin())};
}
}  // namespace

RunMetrics::RunMetrics(const Scenario& s, const Eigen::Vector3d& tremor_direction)
    : s_(s), tremor_direction_(tremor_direction), rate_(static_cast<double>(s.law.config.control_rate_Hz)) {
  const auto steps = static_cast<std::size_t>(s.duration_s * rate_ + 1.0);
  eps_.reserve(steps);
  samples_.reserve(static_cast<std::size_t>(s.duration_s * s.output_rate_Hz + 1.0));
  change_end_s_.assign(s.beta.changes().size(), -1.0);
}

double RunMetrics::change_end(std::size_t index) const {
  const BetaChange& c = s_.beta.changes()[index];
  return change_end_s_[index] >= 0.0 ? change_end_s_[index] : c.t_s + c.ramp_s;
}

void RunMetrics::on_step(const law::Telemetry<4>& tm) {
  eps_.push_back(tm.eps);
  status_ |= tm.status;
  if (tm.status & law::kNonFinite) non_finite_ = true;
}

void RunMetrics::on_sample(double t_s, const law::Telemetry<4>& tm, const PlantTruth& truth,
                           const Eigen::Vector4d& qd, double stored_J) {
  Sample x{t_s, truth.tau_s, truth.tau_e, Eigen::Vector4d::Zero(), qd,
           truth.organ_force_N.dot(tremor_direction_), truth.surgeon_force_N.dot(tremor_direction_), truth.in_contact};
  for (int j = 0; j < 4; ++j) x.tau_d(j) = static_cast<double>(tm.tau_d[static_cast<std::size_t>(j)]);
  if (!x.tau_s.allFinite() || !x.tau_e.allFinite() || !qd.allFinite() || !std::isfinite(stored_J)) non_finite_ = true;
  samples_.push_back(x);
  if (!have_stored_) stored_start_J_ = stored_max_J_ = stored_J;
  have_stored_ = true;
  stored_max_J_ = std::max(stored_max_J_, stored_J);
}

std::pair<std::size_t, std::size_t> RunMetrics::step_span(double from_s, double to_s) const {
  // The step times k / rate_ are non-decreasing in k (a correctly rounded division by a positive
  // constant is monotone): binary searches over k, the same indices as searching stored times.
  const auto first_at = [this](std::size_t lo, double t) {
    std::size_t hi = eps_.size();
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (step_time(mid) < t) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo;
  };
  const std::size_t a = first_at(0, from_s);
  return {a, first_at(a, to_s)};
}

std::vector<RunMetrics::Window> RunMetrics::phases() const {
  std::vector<Window> w;
  double start = 0.0;
  const auto& changes = s_.beta.changes();
  for (std::size_t i = 0; i < changes.size(); ++i) {
    w.push_back({start, changes[i].t_s});
    // An error-bounded ramp still running at the next change (or the end) leaves an empty phase.
    const double next = i + 1 < changes.size() ? changes[i + 1].t_s : s_.duration_s;
    start = std::min(change_end(i), next);
  }
  w.push_back({start, s_.duration_s});
  return w;
}

RunSummary RunMetrics::finish(const PlantEnergy& end) const {
  RunSummary r;
  r.name = s_.name;
  r.source = s_.source;
  r.duration_s = s_.duration_s;
  r.control_rate_Hz = static_cast<double>(s_.law.config.control_rate_Hz);
  r.output_rate_Hz = s_.output_rate_Hz;
  r.seed = s_.seed;
  r.steps = static_cast<long>(eps_.size());
  r.status_seen = status_;

  // Whole run, every step: one pass over the steps for the four joints (the buffer is a few MB;
  // a pass per joint read it four times), each joint's sum in step order as before.
  {
    std::array<double, 4> sq{}, peak{};
    for (const auto& e : eps_) {
      for (std::size_t j = 0; j < 4; ++j) {
        const double v = static_cast<double>(e[j]);
        sq[j] += v * v;
        peak[j] = std::max(peak[j], std::fabs(v));
      }
    }
    for (std::size_t j = 0; j < 4; ++j) {
      r.eps_rms[j] = eps_.empty() ? 0.0 : std::sqrt(sq[j] / static_cast<double>(eps_.size()));
      r.eps_peak[j] = peak[j];
    }
  }

  std::vector<double> sample_t;
  sample_t.reserve(samples_.size());
  for (const Sample& x : samples_) sample_t.push_back(x.t_s);

  // Phases and their steady windows.
  const auto windows = phases();
  for (std::size_t p = 0; p < windows.size(); ++p) {
    PhaseSummary ph;
    ph.start_s = windows[p].from_s;
    ph.end_s = windows[p].to_s;
    ph.beta = s_.beta.at(ph.start_s);
    ph.window_s = std::min(s_.steady_window_s, 0.25 * (ph.end_s - ph.start_s));
    const double w0 = ph.end_s - ph.window_s;
    const auto [a, b] = span(sample_t, w0, ph.end_s);
    const auto [ea, eb] = step_span(w0, ph.end_s);
    for (std::size_t j = 0; j < 4; ++j) {
      JointSteady& js = ph.joint[j];
      const auto i = static_cast<Eigen::Index>(j);
      if (b > a) {
        for (std::size_t k = a; k < b; ++k) {
          js.tau_s += samples_[k].tau_s(i);
          js.tau_e += samples_[k].tau_e(i);
        }
        js.tau_s /= static_cast<double>(b - a);
        js.tau_e /= static_cast<double>(b - a);
      }
      js.resolved = std::fabs(js.tau_s) > kResolvedTorque;
      js.ratio = js.tau_s != 0.0 ? js.tau_e / js.tau_s : 0.0;
      if (eb > ea) {
        double sum = 0.0, sq = 0.0;
        for (std::size_t k = ea; k < eb; ++k) sum += static_cast<double>(eps_[k][j]);
        js.eps_mean = sum / static_cast<double>(eb - ea);
        for (std::size_t k = ea; k < eb; ++k) {
          const double d = static_cast<double>(eps_[k][j]) - js.eps_mean;
          sq += d * d;
        }
        js.eps_rms = std::sqrt(sq / static_cast<double>(eb - ea));
      }
    }
    r.phases.push_back(ph);
  }

  // After each change: peak and settling against the new phase's steady window.
  const auto& changes = s_.beta.changes();
  std::vector<std::array<double, 4>> true_tau_e, true_tau_s;
  if (!changes.empty()) {
    true_tau_e.reserve(samples_.size());
    true_tau_s.reserve(samples_.size());
    for (const Sample& x : samples_) {
      true_tau_e.push_back({x.tau_e(0), x.tau_e(1), x.tau_e(2), x.tau_e(3)});
      true_tau_s.push_back({x.tau_s(0), x.tau_s(1), x.tau_s(2), x.tau_s(3)});
    }
  }
  for (std::size_t c = 0; c < changes.size(); ++c) {
    const PhaseSummary& ph = r.phases[c + 1];
    ChangeSummary ch;
    ch.t_s = changes[c].t_s;
    ch.ramp_s = change_end(c) - ch.t_s;
    ch.ramp_bound = changes[c].ramp_bound;
    ch.beta_from = s_.beta.at(ch.t_s - 1e-12);
    ch.beta_to = changes[c].beta;
    const double settle_from = change_end(c);
    const double w0 = ph.end_s - ph.window_s;
    const auto [a, b] = step_span(ch.t_s, ph.end_s);
    const auto [wa, wb] = step_span(w0, ph.end_s);
    const auto [sa, sb] = span(sample_t, w0, ph.end_s);
    // First what needs only the steady window (the band), then one pass over the steps after
    // the change for the four joints: the peak, the 20 ms moving average's peak and the last step
    // outside the band (a pass per joint and quantity read the same steps twelve times).
    std::array<double, 4> mean{};
    std::array<bool, 4> drifting{};
    for (std::size_t j = 0; j < 4; ++j) {
      mean[j] = ph.joint[j].eps_mean;
      double envelope = 0.0;
      for (std::size_t k = wa; k < wb; ++k) envelope = std::max(envelope, std::fabs(static_cast<double>(eps_[k][j]) - mean[j]));
      double tau_d = 0.0;
      for (std::size_t k = sa; k < sb; ++k) tau_d += samples_[k].tau_d(static_cast<Eigen::Index>(j));
      if (sb > sa) tau_d /= static_cast<double>(sb - sa);
      ch.band[j] = 1.5 * envelope + 0.02 * std::fabs(tau_d);
      // Still drifting: the mean over the window's two halves differ by more than half the band.
      const std::size_t mid = wa + (wb - wa) / 2;
      double m1 = 0.0, m2 = 0.0;
      for (std::size_t k = wa; k < mid; ++k) m1 += static_cast<double>(eps_[k][j]);
      for (std::size_t k = mid; k < wb; ++k) m2 += static_cast<double>(eps_[k][j]);
      drifting[j] = mid > wa && wb > mid &&
                    std::fabs(m2 / static_cast<double>(wb - mid) - m1 / static_cast<double>(mid - wa)) > 0.5 * ch.band[j];
    }
    // The transient: ε_τ − mean through a 20 ms moving average (a window of whole steps).
    const auto window = static_cast<std::size_t>(std::max(1L, std::lround(0.02 * r.control_rate_Hz)));
    std::array<double, 4> peak{}, sum{}, transient{}, last_out{};
    last_out.fill(settle_from);
    for (std::size_t k = a; k < b; ++k) {
      const bool settling = step_time(k) >= settle_from;
      for (std::size_t j = 0; j < 4; ++j) {
        const double d = static_cast<double>(eps_[k][j]) - mean[j];
        peak[j] = std::max(peak[j], std::fabs(d));
        sum[j] += d;
        if (k >= a + window) sum[j] -= static_cast<double>(eps_[k - window][j]) - mean[j];
        if (k + 1 >= a + window) transient[j] = std::max(transient[j], std::fabs(sum[j]) / static_cast<double>(window));
        if (settling && std::fabs(d) > ch.band[j]) last_out[j] = step_time(k);
      }
    }
    for (std::size_t j = 0; j < 4; ++j) {
      ch.peak_eps[j] = peak[j];
      ch.peak_eps_transient[j] = transient[j];
      const double rms_before = r.phases[c].joint[j].eps_rms;
      ch.transient_over_rms[j] = rms_before > 0.0 ? transient[j] / rms_before : 0.0;
      ch.settling_s[j] = drifting[j] ? -1.0 : last_out[j] - settle_from;
    }
    // The organ's force through the change (beta_change_metrics.hpp), between the steady windows.
    const PhaseSummary& before = r.phases[c];
    ch.figures = beta_change_figures(sample_t, true_tau_e, true_tau_s, EpsSteps{eps_.data(), eps_.size()},
                                     r.control_rate_Hz, r.output_rate_Hz, ch.t_s, before.end_s - before.window_s,
                                     before.end_s, w0, ph.end_s);
    r.changes.push_back(ch);
  }

  // Energy.
  r.energy.electrical_in_J = end.electrical_in;
  r.energy.drive_work_J = end.drive_work;
  r.energy.organ_work_J = end.organ_work;
  r.energy.surgeon_work_J = end.surgeon_work;
  r.energy.stored_start_J = stored_start_J_;
  r.energy.stored_end_J = end.stored;
  r.energy.stored_max_J = std::max(stored_max_J_, end.stored);

  // Growth of motion over the last two quarters.
  const double q3 = 0.75 * s_.duration_s, q2 = 0.5 * s_.duration_s;
  const auto [la, lb] = span(sample_t, q3, s_.duration_s + 1.0);
  const auto [pa, pb] = span(sample_t, q2, q3);
  const auto [ela, elb] = step_span(q3, s_.duration_s + 1.0);
  for (std::size_t j = 0; j < 4; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    auto rms = [&](std::size_t a, std::size_t b) {
      double sq = 0.0;
      for (std::size_t k = a; k < b; ++k) sq += samples_[k].qd(i) * samples_[k].qd(i);
      return b > a ? std::sqrt(sq / static_cast<double>(b - a)) : 0.0;
    };
    r.stability.qd_rms_last[j] = rms(la, lb);
    r.stability.qd_rms_prev[j] = rms(pa, pb);
    if (r.stability.qd_rms_last[j] > kRestSpeed)
      r.stability.growth = std::max(r.stability.growth,
                                    r.stability.qd_rms_last[j] / std::max(r.stability.qd_rms_prev[j], kRestSpeed));
  }
  // The last quarter's peak ε_τ, one pass for the four joints.
  for (std::size_t k = ela; k < elb; ++k)
    for (std::size_t j = 0; j < 4; ++j)
      r.stability.eps_peak_last[j] = std::max(r.stability.eps_peak_last[j], std::fabs(static_cast<double>(eps_[k][j])));
  r.stability.non_finite = non_finite_;

  const SurgeonParams& h = s_.plant.surgeon;
  if (h.tremor_rms_m > 0.0) {
    TremorSummary& t = r.tremor;
    t.present = true;
    t.frequency_Hz = h.tremor_frequency_Hz;
    t.to_s = s_.duration_s;
    const double periods = std::floor(0.5 * s_.duration_s * h.tremor_frequency_Hz);
    t.from_s = t.to_s - periods / h.tremor_frequency_Hz;
    const auto [a, b] = span(sample_t, t.from_s - 0.5 / s_.output_rate_Hz, t.to_s);
    std::vector<double> organ, hand;
    for (std::size_t k = a; k < b; ++k) {
      organ.push_back(samples_[k].organ_along_tremor_N);
      hand.push_back(samples_[k].hand_along_tremor_N);
    }
    t.organ_band_rms_N = band_rms(organ, s_.output_rate_Hz, 8.0, 12.0);
    t.surgeon_band_rms_N = band_rms(hand, s_.output_rate_Hz, 8.0, 12.0);
    t.transmission = t.surgeon_band_rms_N > 0.0 ? t.organ_band_rms_N / t.surgeon_band_rms_N : 0.0;
  }
  r.feel = feel(sample_t, r.tremor);
  return r;
}

namespace {
// Below these a joint's τ_s content is not resolved (N·m or N): the motion peak's amplitude, and
// the tremor band's RMS (a sensor count at the joint is ≈ 1 mN·m, docs/control-law.md).
constexpr double kMotionResolved = 5e-3;
constexpr double kTremorResolved = 2e-3;
constexpr double kTwoPi = 6.28318530717958647692;

// x less its least-squares line, times a Hann window.
std::vector<double> detrended_hann(std::vector<double> x) {
  const std::size_t n = x.size();
  if (n < 4) return x;
  double st = 0.0, sy = 0.0, stt = 0.0, sty = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i);
    st += t;
    sy += x[i];
    stt += t * t;
    sty += t * x[i];
  }
  const double m = static_cast<double>(n);
  const double slope = (m * sty - st * sy) / (m * stt - st * st);
  const double offset = (sy - slope * st) / m;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(kTwoPi * static_cast<double>(i) / static_cast<double>(n - 1));
    x[i] = (x[i] - offset - slope * static_cast<double>(i)) * w;
  }
  return x;
}

// The windowed signal's Fourier transform at f (Hz), sampled at rate (Hz); amplitude-scaled so
// that a sine of amplitude A at f gives |X| ≈ A (the Hann window's coherent gain is 1/2).
std::complex<double> dtft(const std::vector<double>& x, double rate_Hz, double f_Hz) {
  std::complex<double> acc = 0.0;
  const double w = kTwoPi * f_Hz / rate_Hz;
  for (std::size_t i = 0; i < x.size(); ++i) acc += x[i] * std::polar(1.0, -w * static_cast<double>(i));
  return acc * (4.0 / static_cast<double>(x.size()));
}
}  // namespace

FeelSummary RunMetrics::feel(const std::vector<double>& sample_t, const TremorSummary& tremor) const {
  FeelSummary f;
  f.to_s = s_.duration_s;
  f.from_s = 0.5 * s_.duration_s;
  const SurgeonParams& h = s_.plant.surgeon;
  bool motion = false;
  for (std::size_t i = 1; i < s_.hand_waypoints.size(); ++i) {
    const HandWaypointSpec& a = s_.hand_waypoints[i - 1];
    const HandWaypointSpec& b = s_.hand_waypoints[i];
    const bool moves = (b.offset_m - a.offset_m).norm() > 0.0 || b.axial_m != a.axial_m;
    if (moves && b.t_s > f.from_s && a.t_s < f.to_s) motion = true;
  }
  for (const HandSineSpec& m : s_.hand_sines)
    if (m.amplitude_m > 0.0 && m.start_s < f.to_s) motion = true;
  const bool trembles = h.tremor_rms_m > 0.0 && tremor.present;
  if (!motion && !trembles) {
    f.why_not = "no waypoint or sine motion, nor tremor, in the second half of the run";
    return f;
  }
  f.wanted = true;
  if (!s_.organ_placement.present) {
    f.why_not = "the scenario has no organ";
    return f;
  }
  for (const BetaChange& c : s_.beta.changes()) {
    if (c.t_s < f.to_s && c.t_s + c.ramp_s > f.from_s) {
      f.why_not = "beta changes in the second half of the run";
      return f;
    }
  }
  // The ratio τ_e / (β τ_s) is the feel only while the tip stays on the organ: where it lifts off
  // τ_e is zero (and the ratio's dB −∞), which says the contact was lost, not how the organ feels.
  {
    const auto [a, b] = span(sample_t, f.from_s, f.to_s);
    std::size_t off = 0;
    for (std::size_t k = a; k < b; ++k) off += samples_[k].in_contact ? 0u : 1u;
    if (off > 0) {
      f.why_not = fmt::format("the tip is off the organ in {} of the {} samples of {:.1f}-{:.1f} s", off, b - a,
                              f.from_s, f.to_s);
      return f;
    }
  }
  f.beta = s_.beta.at(f.from_s);
  f.present = true;
  for (std::size_t j = 0; j < 4; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    FeelJoint& fj = f.joint[j];
    if (motion) {
      const auto [a, b] = span(sample_t, f.from_s, f.to_s);
      std::vector<double> ts, te;
      for (std::size_t k = a; k < b; ++k) {
        ts.push_back(f.beta * samples_[k].tau_s(i));
        te.push_back(samples_[k].tau_e(i));
      }
      ts = detrended_hann(std::move(ts));
      te = detrended_hann(std::move(te));
      // τ_s's spectrum on a 0.01 Hz grid over 0.1–2 Hz (the window's resolution is 2/T_w, the
      // Hann main lobe's half-width; the grid only finds the peaks' tops).
      std::vector<double> freq, mag;
      for (double fr = 0.1; fr <= 2.0 + 1e-9; fr += 0.01) {
        freq.push_back(fr);
        mag.push_back(std::abs(dtft(ts, s_.output_rate_Hz, fr)));
      }
      double top = 0.0;
      for (const double m : mag) top = std::max(top, m);
      for (std::size_t k = 1; k + 1 < mag.size(); ++k) {
        // A peak: a local maximum within a fifth of the band's highest, and resolved.
        if (!(mag[k] >= mag[k - 1] && mag[k] > mag[k + 1]) || mag[k] < 0.2 * top || mag[k] < f.beta * kMotionResolved) continue;
        const std::complex<double> ratio = dtft(te, s_.output_rate_Hz, freq[k]) / dtft(ts, s_.output_rate_Hz, freq[k]);
        const double gain_dB = 20.0 * std::log10(std::abs(ratio));
        const double delay_ms = -std::arg(ratio) / (kTwoPi * freq[k]) * 1e3;
        if (fj.peaks == 0 || std::fabs(gain_dB) > std::fabs(fj.worst_gain_dB)) {
          fj.worst_gain_dB = gain_dB;
          fj.worst_gain_at_Hz = freq[k];
        }
        if (fj.peaks == 0 || std::fabs(delay_ms) > std::fabs(fj.worst_delay_ms)) {
          fj.worst_delay_ms = delay_ms;
          fj.worst_delay_at_Hz = freq[k];
        }
        ++fj.peaks;
      }
      fj.motion = fj.peaks > 0;
    }
    if (trembles) {
      const auto [a, b] = span(sample_t, tremor.from_s - 0.5 / s_.output_rate_Hz, tremor.to_s);
      std::vector<double> ts, te;
      for (std::size_t k = a; k < b; ++k) {
        ts.push_back(samples_[k].tau_s(i));
        te.push_back(samples_[k].tau_e(i));
      }
      const double s_band = f.beta * band_rms(ts, s_.output_rate_Hz, 8.0, 12.0);
      const double e_band = band_rms(te, s_.output_rate_Hz, 8.0, 12.0);
      fj.tremor = s_band > f.beta * kTremorResolved && e_band > 0.0;
      if (fj.tremor) fj.attenuation_dB = 20.0 * std::log10(s_band / e_band);
    }
  }
  return f;
}

std::string status_names(std::uint32_t status) {
  static constexpr std::pair<std::uint32_t, const char*> kNames[] = {
      {law::kNotConfigured, "not_configured"}, {law::kNotReset, "not_reset"},
      {law::kSensor1Saturated, "sensor1_saturated"}, {law::kSensor2Saturated, "sensor2_saturated"},
      {law::kTorqueLimited, "torque_limited"}, {law::kForceCeiling, "force_ceiling"},
      {law::kKinematicSingular, "kinematic_singular"}, {law::kBusUndervoltage, "bus_undervoltage"},
      {law::kTickIrregular, "tick_irregular"}, {law::kOverCurrent, "over_current"},
      {law::kNonFinite, "non_finite"},
  };
  std::string s;
  for (const auto& [bit, name] : kNames) {
    if (!(status & bit)) continue;
    if (!s.empty()) s += ',';
    s += name;
  }
  return s.empty() ? "none" : s;
}

}  // namespace comanip::sim
