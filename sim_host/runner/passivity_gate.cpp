#include "sim_host/runner/passivity_gate.hpp"

#include <fmt/format.h>

#include <limits>

#include "firmware/passivity/rcm_passivity.hpp"

namespace comanip::sim {

PassivityVerdict passivity_verdict(const Scenario& s) {
  PassivityVerdict v;
  v.evaluated = true;
  v.passive = v.surgeon_passive = v.organ_passive = true;
  v.surgeon_margin = v.organ_margin = std::numeric_limits<double>::infinity();
  v.sampled_surgeon_margin = v.sampled_organ_margin = std::numeric_limits<double>::infinity();
  for (const double beta : s.beta.values()) {
    law::RcmParams p = s.law;
    p.gains.beta = static_cast<float>(beta);
    const auto rep = passivity::check_rcm<double>(p);
    if (rep.error) {
      v.input_error = fmt::format("{} ({})", passivity::describe(rep.error.code), rep.error.what);
      v.passive = v.surgeon_passive = v.organ_passive = false;
      return v;
    }
    v.surgeon_passive = v.surgeon_passive && rep.surgeon.passive;
    v.organ_passive = v.organ_passive && rep.organ.passive;
    // The certified margin: a lower bound over the whole workspace, the one the verdict is taken on.
    if (rep.surgeon.margin_bound < v.surgeon_margin) {
      v.surgeon_margin = rep.surgeon.margin_bound;
      v.surgeon_beta = beta;
      v.surgeon_binding = passivity::describe(rep.surgeon.binding, passivity::Port::kSurgeon);
    }
    if (rep.organ.margin_bound < v.organ_margin) {
      v.organ_margin = rep.organ.margin_bound;
      v.organ_beta = beta;
      v.organ_binding = passivity::describe(rep.organ.binding, passivity::Port::kOrgan);
    }
    if (rep.sampled_surgeon.evaluated) v.sampled_surgeon_margin = std::min(v.sampled_surgeon_margin, rep.sampled_surgeon.margin);
    if (rep.sampled_organ.evaluated) v.sampled_organ_margin = std::min(v.sampled_organ_margin, rep.sampled_organ.margin);
  }
  v.passive = v.surgeon_passive && v.organ_passive;
  return v;
}

}  // namespace comanip::sim
