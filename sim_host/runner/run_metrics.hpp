#pragma once
// Accumulates what the summary needs while a scenario runs: the torque error ε_τ at every control
// step (16 bytes a step, for RMS, peaks and settling at full rate; step k is the sample at
// t = k / control rate, so the times are not stored), and the true torques, τ_d and q̇ at the
// output rate; then computes the RunSummary. Definitions (docs/simulation.md):
//  - phase: from the end of a β change (or t = 0) to the next change (or the end); its steady
//    window is its last `steady_window_s` (at most a quarter of the phase);
//  - steady ratio: mean true τ_e over mean true τ_s in that window, per joint;
//  - after a change, per joint: the peak of |ε_τ − its steady mean| up to the end of the phase,
//    and the settling time, from the end of the ramp to the last sample outside a band of 1.5 ×
//    the steady window's envelope of ε_τ plus 2 % of |τ_d|; "not settled" (−1) if ε_τ's mean still
//    drifts across the window by more than half that band;
//  - tremor (if the surgeon has some): RMS in 8–12 Hz of the true organ and hand forces along the
//    tremor direction over the second half of the run, trimmed to whole tremor periods;
//  - the feel under motion: RunSummary::feel (run_summary.hpp).
#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "firmware/law/law_io.hpp"
#include "sim_host/plant/rcm_plant.hpp"
#include "sim_host/runner/huge_page_allocator.hpp"
#include "sim_host/runner/run_summary.hpp"
#include "sim_host/scenario/scenario.hpp"

namespace comanip::sim {

class RunMetrics {
 public:
  // `tremor_direction`: the surgeon's tremor direction in F_r, as resolved for the plant.
  RunMetrics(const Scenario& s, const Eigen::Vector3d& tremor_direction);

  // Every control step, in order from t = 0: the k-th call is the sample at t = k / control rate.
  void on_step(const law::Telemetry<4>& tm);
  // At the output rate.
  void on_sample(double t_s, const law::Telemetry<4>& tm, const PlantTruth& truth, const Eigen::Vector4d& qd,
                 double stored_J);
  void on_non_finite() { non_finite_ = true; }
  // When change `index` of the schedule ended (β at its target in the law): an error-bounded
  // ramp's end is known only then. A change with none recorded ends at t_s + ramp_s.
  void on_beta_change_end(std::size_t index, double t_s) {
    if (index < change_end_s_.size()) change_end_s_[index] = t_s;
  }

  RunSummary finish(const PlantEnergy& end) const;

 private:
  struct Sample {
    double t_s;
    Eigen::Vector4d tau_s, tau_e, tau_d, qd;
    double organ_along_tremor_N, hand_along_tremor_N;  // true forces along the tremor direction
    bool in_contact;                                    // the tip on the organ (the plant's truth)
  };
  struct Window {
    double from_s, to_s;
  };
  std::vector<Window> phases() const;
  // The feel under motion (run_summary.hpp's FeelSummary), from the samples.
  FeelSummary feel(const std::vector<double>& sample_t, const TremorSummary& tremor) const;
  double change_end(std::size_t index) const;
  std::vector<double> change_end_s_;  // per change; < 0: not recorded
  // Steps [a, b) whose sample times k / rate lie in [from, to).
  std::pair<std::size_t, std::size_t> step_span(double from_s, double to_s) const;
  double step_time(std::size_t k) const { return static_cast<double>(k) / rate_; }

  const Scenario& s_;
  Eigen::Vector3d tremor_direction_;
  double rate_;                             // control rate (Hz): step k's time is k / rate_
  std::vector<std::array<float, 4>, HugePageAllocator<std::array<float, 4>>> eps_;  // every step
  std::vector<Sample, HugePageAllocator<Sample>> samples_;                        // output rate
  std::uint32_t status_ = 0;
  double stored_start_J_ = 0.0, stored_max_J_ = 0.0;
  bool have_stored_ = false;
  bool non_finite_ = false;
};

}  // namespace comanip::sim
