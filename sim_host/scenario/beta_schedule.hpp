#pragma once
// The β schedule of a scenario: β starts at the gains' value and changes at given times, each
// change a step (ramp 0, as in the paper's experiment) or a linear ramp over ramp_s. The runner
// stages a new parameter set whenever the scheduled β moves; the law sees whole sets only.
#include <vector>

namespace comanip::sim {

struct BetaChange {
  double t_s = 0.0;     // when the change starts
  double beta = 1.0;    // the value reached
  double ramp_s = 0.0;  // 0: a step
  int line = 0;         // where it was written (for messages), 0 if built in code
};

class BetaSchedule {
 public:
  BetaSchedule() = default;
  BetaSchedule(double initial_beta, std::vector<BetaChange> changes)
      : initial_(initial_beta), changes_(std::move(changes)) {}

  // β at time t: the last change's value once its ramp is over, interpolated during it.
  double at(double t_s) const {
    double beta = initial_;
    for (const BetaChange& c : changes_) {
      if (t_s < c.t_s) break;
      if (c.ramp_s > 0.0 && t_s < c.t_s + c.ramp_s) return beta + (c.beta - beta) * (t_s - c.t_s) / c.ramp_s;
      beta = c.beta;
    }
    return beta;
  }
  double initial() const { return initial_; }
  const std::vector<BetaChange>& changes() const { return changes_; }
  // Every value β takes at rest (the initial one and each change's target): the passivity gate is
  // asked about each, and a ramp moves monotonically between two of them.
  std::vector<double> values() const {
    std::vector<double> v{initial_};
    for (const BetaChange& c : changes_) v.push_back(c.beta);
    return v;
  }

 private:
  double initial_ = 1.0;
  std::vector<BetaChange> changes_;
};

}  // namespace comanip::sim
