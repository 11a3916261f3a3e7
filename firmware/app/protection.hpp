#pragma once
// The I²t thermal model of a motor, the supervisor's over-current protection that keeps state
// (gauge_hold_detector.hpp and encoder_jump_detector.hpp hold the sensors' and the encoders').
// Constant time, no allocation; called from the control interrupt.
#include <cstdint>

namespace comanip::app {

// I²t per motor. The model integrates the heating above what the motor sheds at its continuous
// rating,
//     E(t) = ∫ (i² − i_cont²) dt,   clamped at E ≥ 0,
// and trips when E reaches E_max = (i_peak² − i_cont²) · t_peak: the motor may carry i_peak for
// t_peak from a model at rest. For a constant current i > i_cont from E = 0 the time to trip is
//     t_trip = E_max / (i² − i_cont²).
// The figures come from the motor's data (docs/board-firmware.md): i_cont from the thermal
// resistance and the winding's temperature limit, i_peak the drive's current limit, t_peak from
// the winding's thermal time constant. Summed with compensation (Kahan), so that a few 10⁴ steps
// of 10⁻⁴ s stay within one step of the exact sum in float.
struct I2tConfig {
  float continuous_A = 1.0f;
  float peak_A = 3.0f;
  float peak_time_s = 1.0f;
  float limit_A2s() const { return (peak_A * peak_A - continuous_A * continuous_A) * peak_time_s; }
  bool valid() const {
    return continuous_A > 0.0f && peak_A > continuous_A && peak_time_s > 0.0f && limit_A2s() < 1.0e6f;
  }
};

class I2tModel {
 public:
  // One step of dt_s at current i (A, either sign). True while E ≥ E_max.
  bool update(float current_A, const I2tConfig& c, float dt_s) {
    const float increment = (current_A * current_A - c.continuous_A * c.continuous_A) * dt_s;
    const float y = increment - compensation_;
    const float t = energy_ + y;
    compensation_ = (t - energy_) - y;
    energy_ = t;
    if (!(energy_ > 0.0f)) {  // also NaN: the current was not finite (the law faults on that)
      energy_ = 0.0f;
      compensation_ = 0.0f;
    }
    return energy_ >= c.limit_A2s();
  }
  // Starts the model hot (at its limit): after a reset that lost the state of a tripped motor.
  void set_hot(const I2tConfig& c) {
    energy_ = c.limit_A2s();
    compensation_ = 0.0f;
  }
  float energy_A2s() const { return energy_; }

 private:
  float energy_ = 0.0f;
  float compensation_ = 0.0f;
};

}  // namespace comanip::app
