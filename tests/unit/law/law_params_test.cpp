// Validation of a whole parameter set (law/law_params.hpp): each kind of bad value is refused and
// named; the reference set passes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "firmware/law/rcm_law.hpp"

using comanip::law::ParamErrorCode;
using comanip::law::RcmParams;
using comanip::law::reference_rcm_params;
using comanip::law::validate;

namespace {
// `name`: the dotted name of the CAN table and the configuration walk ("kp[2]", "motors[1].x").
void expect_refused(const RcmParams& p, ParamErrorCode code, const char* name) {
  const auto e = validate(p);
  char got[96];
  comanip::law::format_error_name(e, got);
  EXPECT_EQ(e.code, code) << "expected " << name << ", got '" << got << "'";
  EXPECT_STREQ(got, name);
}
}  // namespace

TEST(LawParams, ReferenceSetIsValid) {
  const auto e = validate(reference_rcm_params());
  EXPECT_FALSE(static_cast<bool>(e)) << e.name;
}

TEST(LawParams, BetaMustBeInItsRange) {
  auto p = reference_rcm_params();
  p.gains.beta = 0.0f;
  expect_refused(p, ParamErrorCode::kOutOfRange, "beta");
  p.gains.beta = 1.5f;
  expect_refused(p, ParamErrorCode::kOutOfRange, "beta");
  p.gains.beta = std::numeric_limits<float>::quiet_NaN();
  expect_refused(p, ParamErrorCode::kNotFinite, "beta");
  p.gains.beta = 1.0f;  // the edge of (0, 1] is allowed
  EXPECT_FALSE(static_cast<bool>(validate(p)));
}

TEST(LawParams, PerJointGainsNameTheirJoint) {
  auto p = reference_rcm_params();
  p.gains.ki_per_s[2] = -1.0f;
  expect_refused(p, ParamErrorCode::kOutOfRange, "ki[2]");
  p = reference_rcm_params();
  p.gains.damping[3] = std::numeric_limits<float>::infinity();
  expect_refused(p, ParamErrorCode::kNotFinite, "damping[3]");
  p = reference_rcm_params();
  p.gains.damping[0] = 0.0f;  // B must be positive definite
  expect_refused(p, ParamErrorCode::kOutOfRange, "damping[0]");
}

TEST(LawParams, FilterCutoffMustStayFarBelowTheControlRate) {
  auto p = reference_rcm_params();
  p.config.control_rate_Hz = 1000.0f;
  p.config.tick_rate_Hz = 1000.0f;
  p.gains.filter_cutoff_Hz[1] = 60.0f;  // in the spec's range, but above 1000/20
  expect_refused(p, ParamErrorCode::kInconsistent, "filter_cutoff[1]");
}

TEST(LawParams, TickRateMustBeAWholeMultiple) {
  auto p = reference_rcm_params();
  p.config.tick_rate_Hz = 15000.0f;
  expect_refused(p, ParamErrorCode::kInconsistent, "tick_rate_Hz");
  p.config.tick_rate_Hz = 1.0e6f;  // a µs timer: fine
  EXPECT_FALSE(static_cast<bool>(validate(p)));
}

TEST(LawParams, HardwareDescriptionIsChecked) {
  auto p = reference_rcm_params();
  p.config.motors[1].resistance_ohm = 0.0f;
  expect_refused(p, ParamErrorCode::kOutOfRange, "motors[1].resistance_ohm");
  p = reference_rcm_params();
  p.config.encoders[2].counter_bits = 40;
  expect_refused(p, ParamErrorCode::kOutOfRange, "encoders[2].counter_bits");
  p = reference_rcm_params();
  p.config.sensor2.calibration.row(4).setZero();  // singular: cannot be tared against
  expect_refused(p, ParamErrorCode::kInconsistent, "sensor2.calibration");
  p = reference_rcm_params();
  p.config.sensor1.carried_mass_kg = -0.1f;
  expect_refused(p, ParamErrorCode::kOutOfRange, "sensor1.carried_mass_kg");
  p = reference_rcm_params();
  p.config.arm.pitch_tilt_rad = 0.0f;  // the yaw singularity at the home pose
  expect_refused(p, ParamErrorCode::kOutOfRange, "arm.pitch_tilt_rad");
  p = reference_rcm_params();
  p.config.duty_limit = 1.2f;
  expect_refused(p, ParamErrorCode::kOutOfRange, "duty_limit");
}

// Every gain is visited once, with a spec whose default lies inside its range.
TEST(LawParams, EveryGainHasASpec) {
  auto p = reference_rcm_params();
  int visited = 0;
  comanip::law::for_each_gain<4>(p.gains, [&](const comanip::law::GainSpec& s, float& v, int) {
    ++visited;
    EXPECT_GT(std::strlen(s.name), 0u);
    EXPECT_LE(s.min, v);
    EXPECT_LE(v, s.max);
  });
  EXPECT_EQ(visited, 1 + 5 * 4 + 1);
}
