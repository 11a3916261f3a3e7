#pragma once
// The law and the minimal plant in lockstep, in simulated time: sample at tick k, step the law,
// hold its duties over [k, k+1) while the plant integrates (one period of delay, as on the board).
#include <array>
#include <cstdint>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/minimal_plant/minimal_plant.hpp"

namespace comanip::sim {

// The plant matching a law parameter set: same geometry, motors, encoders and sensors (the
// sensors' true calibration is the one the firmware holds; no gauge noise).
MinimalPlantParams plant_for(const law::RcmParams& p);

template <class Law>
class LoopRig {
 public:
  LoopRig(const law::RcmParams& params, const MinimalPlantParams& plant_params, const Vec4d& q0)
      : plant_(plant_params, q0) {
    (void)law_.stage(params);
    (void)law_.commit();
    const auto first = plant_.sample(tick_);
    law_.reset(first, q0.cast<float>());
    period_s_ = 1.0 / static_cast<double>(params.config.control_rate_Hz);
  }

  // One control period. Returns the law's outputs.
  typename Law::Out step() {
    ++tick_;
    last_ = law_.step(plant_.sample(tick_));
    plant_.step(last_.duty, period_s_);
    return last_;
  }
  template <class F>
  void run(double seconds, F&& each_step) {
    const auto steps = static_cast<long>(seconds / period_s_ + 0.5);
    for (long k = 0; k < steps; ++k) each_step(step());
  }
  void run(double seconds) {
    run(seconds, [](const typename Law::Out&) {});
  }

  Law& law() { return law_; }
  MinimalPlant& plant() { return plant_; }
  const typename Law::Out& last() const { return last_; }
  double period_s() const { return period_s_; }

 private:
  Law law_{};
  MinimalPlant plant_;
  std::uint32_t tick_ = 0;
  double period_s_ = 1e-4;
  typename Law::Out last_{};
};

}  // namespace comanip::sim
