#pragma once
// C_τ(s) = K_p + K_i/s (eq. 4), per joint, with τ_d as feedforward: τ_c = τ_d + C_τ ε (docs/control-law.md
// step 6). The integral is discretised by the rectangle rule on the current sample,
//   I[k] = I[k−1] + (K_i T) ε[k],
// so its coefficient is K_i·T (what is stored; it fits fixed point where K_i does not).
//
// Anti-windup by conditional integration: when the joint command is at a limit and the new error
// would push it further into that limit, the integral keeps its previous value. The integral is
// also bounded on its own so that a long saturation cannot store more than the joint can deliver.
#include "firmware/math/scalar.hpp"

namespace comanip::control {

template <class S>
class PiCompensator {
 public:
  void reset(S integral) { integral_ = integral; }
  S integral() const { return integral_; }

  // The integral if this sample's error is accepted (bounded).
  S tentative(S eps, S ki_T, S bound) const {
    return math::clamp_abs(integral_ + ki_T * eps, bound);
  }
  void accept(S integral) { integral_ = integral; }

 private:
  S integral_{};
};

}  // namespace comanip::control
