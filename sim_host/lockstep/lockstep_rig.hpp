#pragma once
// The law and a plant in lockstep, in simulated time (the simulator owns time, as PX4's lockstep
// scheduler). As on the board, the duties computed from the sample taken at tick k reach the
// bridges at tick k+1: the ADCs sample at the PWM timer's update, the interrupt computes during
// period k and writes the compare registers, whose preload makes them take effect at the next
// update. So over [k, k+1) the plant integrates under the duties of sample k−1 — one period of
// delay, the one the passivity analysis's sampled-data check assumes. No wall clock anywhere.
//
// Plant: anything with `law::RawSample<4> sample(std::uint32_t tick)` and
// `void step(const std::array<float, 4>& duty, double dt_s)`.
#include <array>
#include <cstdint>
#include <utility>

namespace comanip::sim {

template <class Law, class Plant>
class LockstepRig {
 public:
  using Out = typename Law::Out;

  // Stages and commits `params`, references the encoders at the plant's q0.
  template <class Params, class JointVector>
  LockstepRig(const Params& params, Plant plant, const JointVector& q0) : plant_(std::move(plant)) {
    ok_ = !law_.stage(params) && law_.commit();
    law_.reset(plant_.sample(tick_), q0.template cast<float>());
    period_s_ = 1.0 / static_cast<double>(params.config.control_rate_Hz);
  }
  // False if the law refused the initial parameter set.
  bool configured() const { return ok_; }

  // One control period: sample at tick k, step the law, integrate the plant over [k, k+1) under
  // the duties held from the previous step, then hold this step's for the next period.
  const Out& step() {
    ++tick_;
    last_ = law_.step(plant_.sample(tick_));
    plant_.step(applied_duty_, period_s_);
    applied_duty_ = last_.duty;
    return last_;
  }
  template <class F>
  void run(double seconds, F&& each_step) {
    const auto steps = static_cast<long>(seconds / period_s_ + 0.5);
    for (long k = 0; k < steps; ++k) each_step(step());
  }
  void run(double seconds) {
    run(seconds, [](const Out&) {});
  }

  Law& law() { return law_; }
  Plant& plant() { return plant_; }
  const Out& last() const { return last_; }
  // The duties the bridges apply over the current period (the previous step's).
  const std::array<float, 4>& applied_duty() const { return applied_duty_; }
  double period_s() const { return period_s_; }
  std::uint32_t tick() const { return tick_; }

 private:
  Law law_{};
  Plant plant_;
  std::uint32_t tick_ = 0;
  double period_s_ = 1e-4;
  Out last_{};
  std::array<float, 4> applied_duty_{};  // what the bridges apply now (zero before the first step)
  bool ok_ = false;
};

}  // namespace comanip::sim
