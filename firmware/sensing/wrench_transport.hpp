#pragma once
// T12 of the paper (section 2.1): the surgeon's wrench measured at O2 moved to O1,
//   −w_u = T12 (−w_s),  T12 = [[I, 0], [−[O2O1]×, I]]   for w = [f; m],
// i.e. the force is unchanged and the moment about O1 is m_O1 = m_O2 − O2O1 × f.
#include "firmware/math/geometry.hpp"

namespace comanip::sensing {

template <class S>
math::Mat6<S> t12_matrix(const math::Vec3<S>& o2_to_o1) {
  math::Mat6<S> T = math::Mat6<S>::Identity();
  T.template block<3, 3>(3, 0) = -math::skew(o2_to_o1);
  return T;
}

// T12 applied without forming the matrix (what the control step uses).
template <class S>
math::Vec6<S> transport_o2_to_o1(const math::Vec6<S>& wrench_at_o2, const math::Vec3<S>& o2_to_o1) {
  math::Vec6<S> w = wrench_at_o2;
  w.template tail<3>() -= o2_to_o1.cross(wrench_at_o2.template head<3>());
  return w;
}

}  // namespace comanip::sensing
