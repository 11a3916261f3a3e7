// T12 (docs/control-law.md, step 2): the surgeon's wrench at O2 moved to O1, against hand-computed moments,
// the moment about an arbitrary third point, and the power with a rigid-body twist.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "firmware/math/geometry.hpp"
#include "firmware/sensing/wrench_transport.hpp"

using comanip::sensing::t12_matrix;
using comanip::sensing::transport_o2_to_o1;

namespace {

using Vec3d = Eigen::Vector3d;
using Vec6d = Eigen::Matrix<double, 6, 1>;
using Mat6d = Eigen::Matrix<double, 6, 6>;

// a × b written out component by component (independent of Eigen's cross()).
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return Vec3d(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}

Vec6d wrench(double fx, double fy, double fz, double mx, double my, double mz) {
  return (Vec6d() << fx, fy, fz, mx, my, mz).finished();
}

void expect_vec6_near(const Vec6d& actual, const Vec6d& expected, double tol) {
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(actual(i), expected(i), tol) << "component " << i;
}

}  // namespace

// f = (0, 0, −2) N at O2, no moment, O2O1 = (0.1, 0, 0) m. The moment about O1 is
// (O2 − O1) × f = (−0.1, 0, 0) × (0, 0, −2) = (0·(−2) − 0·0, 0·0 − (−0.1)(−2), 0) = (0, −0.2, 0).
TEST(WrenchTransport, DownwardForceOffsetAlongX) {
  const Vec6d w2 = wrench(0.0, 0.0, -2.0, 0.0, 0.0, 0.0);
  const Vec3d r(0.1, 0.0, 0.0);
  const Vec6d expected = wrench(0.0, 0.0, -2.0, 0.0, -0.2, 0.0);
  expect_vec6_near(transport_o2_to_o1(w2, r), expected, 1e-15);
  expect_vec6_near(t12_matrix(r) * w2, expected, 1e-15);
}

// f = (1, 0, 0) N and m = (0, 0, 0.05) N·m at O2, the tip 0.25 m below the handle:
// O2O1 = (0, 0, −0.25). (O2 − O1) × f = (0, 0, 0.25) × (1, 0, 0) = (0, 0.25, 0), so
// m_O1 = (0, 0.25, 0.05).
TEST(WrenchTransport, LateralForceOnAVerticalInstrument) {
  const Vec6d w2 = wrench(1.0, 0.0, 0.0, 0.0, 0.0, 0.05);
  const Vec3d r(0.0, 0.0, -0.25);
  const Vec6d expected = wrench(1.0, 0.0, 0.0, 0.0, 0.25, 0.05);
  expect_vec6_near(transport_o2_to_o1(w2, r), expected, 1e-15);
  expect_vec6_near(t12_matrix(r) * w2, expected, 1e-15);
}

// T12 = [[I, 0], [−[r]×, I]]: for r = (0.1, 0.2, 0.3), −[r]× = [[0, 0.3, −0.2], [−0.3, 0, 0.1],
// [0.2, −0.1, 0]], written out.
TEST(WrenchTransport, T12MatrixEntries) {
  const Mat6d T = t12_matrix(Vec3d(0.1, 0.2, 0.3));
  Mat6d expected = Mat6d::Identity();
  // The block sits in the moment rows (3..5) and the force columns (0..2).
  expected(3, 1) = 0.3;
  expected(3, 2) = -0.2;
  expected(4, 0) = -0.3;
  expected(4, 2) = 0.1;
  expected(5, 0) = 0.2;
  expected(5, 1) = -0.1;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(T(i, j), expected(i, j), 1e-15) << i << "," << j;
}

// The same physical wrench has the same moment about any point P: m_P = m_O2 + (O2 − P) × f =
// m_O1 + (O1 − P) × f, with O1 = O2 + O2O1; the matrix and the matrix-free forms agree; and the
// power with any rigid-body twist is the same at both points (v_O2 = v_O1 + ω × (O2 − O1)).
TEST(WrenchTransport, MomentAboutAThirdPointAndPowerArePreserved) {
  const Vec3d O2(0.3, -0.1, 0.4);
  const Vec3d r(-0.05, 0.12, -0.21);  // O2O1
  const Vec3d O1 = O2 + r;
  const Vec3d points[] = {Vec3d(0.0, 0.0, 0.0), Vec3d(1.0, -2.0, 0.5), Vec3d(-0.3, 0.7, -0.9)};
  const Vec6d wrenches[] = {wrench(1.5, -2.0, 0.7, 0.03, -0.08, 0.11),
                            wrench(-4.0, 0.2, 9.0, -0.2, 0.0, 0.05)};
  for (const Vec6d& w2 : wrenches) {
    const Vec6d w1 = transport_o2_to_o1(w2, r);
    expect_vec6_near(t12_matrix(r) * w2, w1, 1e-15);
    const Vec3d f = w2.head<3>();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(w1(i), f(i), 0.0);  // force unchanged
    for (const Vec3d& P : points) {
      const Vec3d m_p_from_o2 = w2.tail<3>() + cross(O2 - P, f);
      const Vec3d m_p_from_o1 = w1.tail<3>() + cross(O1 - P, w1.head<3>());
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(m_p_from_o1(i), m_p_from_o2(i), 1e-14);
    }
    const Vec3d v1(0.02, -0.01, 0.005);
    const Vec3d omega(0.3, -0.7, 0.2);
    const Vec3d v2 = v1 + cross(omega, O2 - O1);
    const double p1 = w1.head<3>().dot(v1) + w1.tail<3>().dot(omega);
    const double p2 = w2.head<3>().dot(v2) + w2.tail<3>().dot(omega);
    EXPECT_NEAR(p1, p2, 1e-14);
  }
}

// The float instantiation (the one the control step runs) gives the hand-computed case too.
TEST(WrenchTransport, FloatInstantiation) {
  Eigen::Matrix<float, 6, 1> w2;
  w2 << 0.0f, 0.0f, -2.0f, 0.0f, 0.0f, 0.0f;
  const Eigen::Vector3f r(0.1f, 0.0f, 0.0f);
  const Eigen::Matrix<float, 6, 1> w1 = transport_o2_to_o1(w2, r);
  const Eigen::Matrix<float, 6, 1> w1m = t12_matrix(r) * w2;
  EXPECT_NEAR(static_cast<double>(w1(4)), -0.2, 1e-7);
  EXPECT_NEAR(static_cast<double>(w1m(4)), -0.2, 1e-7);
  EXPECT_NEAR(static_cast<double>(w1(2)), -2.0, 0.0);
  EXPECT_NEAR(static_cast<double>(w1(3)), 0.0, 1e-7);
  EXPECT_NEAR(static_cast<double>(w1(5)), 0.0, 1e-7);
}
