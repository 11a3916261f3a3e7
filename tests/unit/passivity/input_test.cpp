// Malformed input to the analysis is refused with a reason (what, which joint), before any
// verdict: NaN, non-symmetric matrices, B not positive definite, β outside (0, 1], bad cutoffs,
// an inertia callback returning garbage, grids beyond the bounded budget, a bad sampled model.
#include <gtest/gtest.h>

#include <cstring>

#include "tests/unit/passivity/passivity_test_support.hpp"

using namespace passivity_test;

namespace {

using G2 = LoopGains<2, double>;
using M2 = RealMatrix<2, double>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

G2 good() {
  G2 g;
  g.beta = 0.5;
  g.kp = 0.5 * M2::Identity();
  g.ki = 2.0 * M2::Identity();
  g.damping = M2::Identity();
  g.cutoff_rad_s.setConstant(10.0);
  return g;
}

InputError run(const G2& g, const M2& M = M2::Identity()) { return check_constant<2>(g, M).error; }

InputError run_with(const CheckOptions<2, double>& o) {
  return check<2, double>(good(), ConstantInertia<2>{M2::Identity()}, o).error;
}

bool is(const InputError& e, InputErrorCode code, const char* what, int joint) {
  return e.code == code && std::strcmp(e.what, what) == 0 && e.joint == joint;
}

}  // namespace

TEST(PassivityInput, GoodSetIsAccepted) { EXPECT_FALSE(run(good())); }

TEST(PassivityInput, NotANumberIsRefused) {
  G2 g = good();
  g.kp(1, 1) = kNaN;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotFinite, "kp", -1));
  g = good();
  g.beta = kNaN;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotFinite, "beta", -1));
  g = good();
  g.cutoff_rad_s(1) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotFinite, "filter_cutoff", 1));
  g = good();
  g.damping(0, 1) = kNaN;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotFinite, "damping", -1));
}

TEST(PassivityInput, NonSymmetricMatricesAreRefused) {
  G2 g = good();
  g.damping(0, 1) = 0.2;  // B(1, 0) stays 0
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotSymmetric, "damping", 0));
  g = good();
  g.ki(1, 0) = 0.3;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotSymmetric, "ki", 0));
  g = good();
  g.kp(0, 1) = -0.1;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotSymmetric, "kp", 0));
}

// B must be positive definite: a negative diagonal names its joint; a symmetric B with positive
// diagonal but a negative eigenvalue ([[1, 2], [2, 1]]: −1 and 3) is refused as a whole.
TEST(PassivityInput, DampingNotPositiveDefiniteIsRefused) {
  G2 g = good();
  g.damping(1, 1) = -0.5;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotPositiveDefinite, "damping", 1));
  g.damping(1, 1) = 0.0;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotPositiveDefinite, "damping", 1));
  g = good();
  g.damping << 1.0, 2.0, 2.0, 1.0;
  EXPECT_TRUE(is(run(g), InputErrorCode::kNotPositiveDefinite, "damping", -1));
}

TEST(PassivityInput, BetaAndCutoffOutOfRangeAreRefused) {
  G2 g = good();
  for (const double beta : {0.0, -0.5, 1.0000001, 2.0}) {
    g.beta = beta;
    EXPECT_TRUE(is(run(g), InputErrorCode::kOutOfRange, "beta", -1)) << beta;
  }
  g.beta = 1.0;
  EXPECT_FALSE(run(g));
  g = good();
  g.cutoff_rad_s(0) = 0.0;
  EXPECT_TRUE(is(run(g), InputErrorCode::kOutOfRange, "filter_cutoff", 0));
}

// The inertia comes from a callback (the arm model): checked at every configuration.
TEST(PassivityInput, BadInertiaIsRefused) {
  M2 M = M2::Identity();
  M(0, 1) = kNaN;
  EXPECT_TRUE(is(run(good(), M), InputErrorCode::kNotFinite, "inertia", -1));
  M << 1.0, 0.3, 0.0, 1.0;
  EXPECT_TRUE(is(run(good(), M), InputErrorCode::kNotSymmetric, "inertia", 0));
  M << 1.0, 0.0, 0.0, -0.01;
  EXPECT_TRUE(is(run(good(), M), InputErrorCode::kNotPositiveDefinite, "inertia", -1));
  // Rounding-level asymmetry (what a float arm model produces) is accepted and symmetrised.
  M << 1.0, 0.3, 0.3 * (1.0 + 1e-12), 1.0;
  EXPECT_FALSE(run(good(), M));
}

TEST(PassivityInput, GridsBeyondTheBudgetAreRefused) {
  CheckOptions<2, double> o = one_point_options<2>();
  o.workspace.count = {0, 1};
  EXPECT_TRUE(is(run_with(o), InputErrorCode::kBadGrid,
                 "workspace", 0));
  o.workspace.count = {kMaxPointsPerJoint + 1, 1};
  EXPECT_TRUE(run_with(o));
  o.workspace.count = {64, 64};  // 4096 configurations: the bound itself
  o.frequencies = FrequencyGrid<double>{1.0, 10.0, 1};
  EXPECT_FALSE(run_with(o));
  o = one_point_options<2>();
  o.frequencies = FrequencyGrid<double>{1e-3, 1e6, 100};  // 901 frequencies > kMaxFrequencies
  EXPECT_TRUE(is(run_with(o), InputErrorCode::kBadGrid,
                 "frequencies", -1));
  o.frequencies = FrequencyGrid<double>{-1.0, 1e6, 6};
  EXPECT_TRUE(run_with(o));
  o = one_point_options<2>();
  o.workspace.lo(1) = 1.0;
  o.workspace.hi(1) = 0.0;
  EXPECT_TRUE(is(run_with(o), InputErrorCode::kBadGrid,
                 "workspace", 1));
}

TEST(PassivityInput, BadSampledModelIsRefused) {
  CheckOptions<2, double> o = one_point_options<2>();
  o.sampled = true;
  auto err = [&](const SampledLoop<2, double>& sd) {
    return check<2, double>(good(), ConstantInertia<2>{M2::Identity()}, o, &sd).error;
  };
  SampledLoop<2, double> sd;
  EXPECT_FALSE(err(sd));
  sd.period_s = 0.0;
  EXPECT_TRUE(is(err(sd), InputErrorCode::kOutOfRange, "period", -1));
  sd = {};
  sd.velocity_alpha = kNaN;
  EXPECT_TRUE(is(err(sd), InputErrorCode::kNotFinite, "velocity_alpha", -1));
  sd = {};
  sd.electrical_damping(1) = -1.0;
  EXPECT_TRUE(is(err(sd), InputErrorCode::kOutOfRange, "electrical_damping", 1));
  sd = {};
  sd.delay_periods = -1;
  EXPECT_TRUE(is(err(sd), InputErrorCode::kOutOfRange, "delay_periods", -1));
}
