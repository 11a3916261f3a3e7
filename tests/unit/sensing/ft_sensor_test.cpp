// The F/T sensor pipeline (docs/control-law.md, step 1) against hand-computed wrenches: calibration,
// weight compensation with a tare that stays valid when the pose changes, rotation into F_r, and
// rail detection.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "firmware/math/geometry.hpp"
#include "firmware/sensing/ft_sensor.hpp"
#include "firmware/sensing/tare.hpp"

using comanip::math::rot_x;
using comanip::math::rot_z;
using comanip::sensing::FtSensorConfig;
using comanip::sensing::GaugeCounts;
using comanip::sensing::Mat3f;
using comanip::sensing::Mat6f;
using comanip::sensing::Vec3f;
using comanip::sensing::Vec6f;

namespace {

using Vec6d = Eigen::Matrix<double, 6, 1>;

constexpr float kHalfPi = 1.57079632679489662f;

// A dense, diagonally dominant (hence invertible) calibration: force rows in N/V, moment rows in
// N·m/V, with cross-talk in every entry. Kept as a plain array so expectations are computed
// without Eigen.
constexpr double kCal[6][6] = {
    {12.0, -1.5, 0.8, 2.0, -0.6, 1.1},      {0.9, 11.0, -1.2, 0.4, 1.7, -0.3},
    {-0.7, 0.5, 25.0, -1.0, 0.2, 0.6},      {0.02, -0.05, 0.01, 0.30, -0.04, 0.03},
    {-0.03, 0.01, 0.04, 0.02, 0.28, -0.05}, {0.05, 0.02, -0.01, -0.03, 0.01, 0.35}};

Mat6f calibration_f() {
  Mat6f C;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = static_cast<float>(kCal[i][j]);
  return C;
}

Eigen::Matrix<double, 6, 6> calibration_d() {
  Eigen::Matrix<double, 6, 6> C;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = kCal[i][j];
  return C;
}

GaugeCounts all_counts(std::uint16_t n) {
  return {n, n, n, n, n, n};
}

std::uint16_t& at(GaugeCounts& c, int i) {
  return c[static_cast<std::size_t>(i)];
}

// Largest wrench error that half an ADC count on every gauge can cause, per block (forces,
// moments): |Δw_i| ≤ ½ vpc Σ_j |C_ij|, maximised over the rows of the block, plus float slack
// (volts ~2 V carry ~2e-7 V of float error, times C's row sums of at most 28 N/V or 0.45 N·m/V).
// The poses used below are signed axis permutations, so the per-block bound also holds in F_r.
Vec6d quantisation_bound(float volts_per_count) {
  Vec6d bound;
  for (int block = 0; block < 2; ++block) {
    double worst = 0.0;
    for (int i = 3 * block; i < 3 * block + 3; ++i) {
      double row = 0.0;
      for (int j = 0; j < 6; ++j) row += std::fabs(kCal[i][j]);
      worst = std::fmax(worst, 0.5 * static_cast<double>(volts_per_count) * row);
    }
    const double slack = block == 0 ? 5e-5 : 5e-6;
    for (int i = 3 * block; i < 3 * block + 3; ++i) bound(i) = worst + slack;
  }
  return bound;
}

// The counts a sensor whose true gauge offset is bias_V produces under a wrench w_sensor (in F_i at
// O_i): V = bias + C⁻¹ w, rounded to the nearest count. This is the test's model of the gauges.
GaugeCounts synthesize_counts(const Eigen::Matrix<double, 6, 1>& w_sensor,
                              const Eigen::Matrix<double, 6, 1>& bias_V, float volts_per_count) {
  const Eigen::Matrix<double, 6, 1> V = bias_V + calibration_d().inverse() * w_sensor;
  GaugeCounts counts{};
  for (int i = 0; i < 6; ++i)
    at(counts, i) =
        static_cast<std::uint16_t>(std::lround(V(i) / static_cast<double>(volts_per_count)));
  return counts;
}

// The carried body of the weight tests: m = 0.3 kg at c = (0.01, −0.02, 0.05) m in F_i, g = 9.81.
constexpr float kMass = 0.3f;
const Vec3f kCom(0.01f, -0.02f, 0.05f);
const Vec3f kGravity(0.0f, 0.0f, -9.81f);

// Pose A, R = I: g_i = (0, 0, −9.81), f = m g_i = (0, 0, −2.943) N,
//   c × f = (c_y f_z − c_z f_y, c_z f_x − c_x f_z, c_x f_y − c_y f_x)
//         = (−0.02·−2.943, −0.01·−2.943, 0) = (0.05886, 0.02943, 0) N·m.
const Vec6d kWeightA = (Vec6d() << 0.0, 0.0, -2.943, 0.05886, 0.02943, 0.0).finished();
// Pose B, R = Rx(90°) = [[1,0,0],[0,0,−1],[0,1,0]]: g_i = Rᵀ g = (0, −9.81, 0), f = (0, −2.943, 0),
//   c × f = (−c_z f_y, 0, c_x f_y) = (0.14715, 0, −0.02943) N·m.
const Vec6d kWeightB = (Vec6d() << 0.0, -2.943, 0.0, 0.14715, 0.0, -0.02943).finished();

Mat3f pose_a() {
  return Mat3f::Identity();
}
Mat3f pose_b() {
  return rot_x(kHalfPi);
}

// True gauge offsets of the simulated sensor (unknown to the firmware until it tares).
Vec6d true_bias() {
  return (Vec6d() << 1.60, 1.71, 1.64, 1.62, 1.69, 1.66).finished();
}

FtSensorConfig weight_config() {
  FtSensorConfig c;
  c.calibration = calibration_f();
  c.carried_mass_kg = kMass;
  c.carried_com_m = kCom;
  return c;
}

void expect_wrench_near(const Vec6f& w, const Vec6d& expected, const Vec6d& tol, const char* what) {
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(static_cast<double>(w(i)), expected(i), tol(i)) << what << " component " << i;
}

void expect_wrench_near(const Vec6f& w, const Vec6d& expected, double tol, const char* what) {
  expect_wrench_near(w, expected, Vec6d::Constant(tol), what);
}

}  // namespace

// With V − bias = 0.5 V on gauge k alone (1/1024 V per count, bias 2 V = 2048 counts, gauge k at
// 2560 counts: all exact in float), the wrench is 0.5 × column k of C.
TEST(FtSensor, CalibrationColumnByColumn) {
  FtSensorConfig c;
  c.calibration = calibration_f();
  c.volts_per_count = 1.0f / 1024.0f;
  c.bias_V = Vec6f::Constant(2.0f);
  for (int k = 0; k < 6; ++k) {
    GaugeCounts counts = all_counts(2048);
    at(counts, k) = 2560;
    const auto r = comanip::sensing::read_wrench(c, counts, Mat3f::Identity(), kGravity);
    EXPECT_FALSE(r.saturated);
    for (int i = 0; i < 6; ++i)
      EXPECT_NEAR(static_cast<double>(r.wrench_r(i)), 0.5 * kCal[i][k], 1e-5)
          << "gauge " << k << " component " << i;
  }
}

// A general reading: per-gauge bias b_i = 2 + i/8 V, V − b = (0.25, −0.5, 0.125, 0.75, −0.25, 0.5)
// V; the wrench is C (V − b), computed here by an explicit double loop over the calibration array.
TEST(FtSensor, CalibrationOfGeneralReading) {
  FtSensorConfig c;
  c.calibration = calibration_f();
  c.volts_per_count = 1.0f / 1024.0f;
  const double d[6] = {0.25, -0.5, 0.125, 0.75, -0.25, 0.5};
  GaugeCounts counts{};
  for (int i = 0; i < 6; ++i) {
    c.bias_V(i) = 2.0f + 0.125f * static_cast<float>(i);
    // (2 + i/8 + d_i) V × 1024 counts/V: 2048 + 128 i + 1024 d_i, an integer.
    at(counts, i) = static_cast<std::uint16_t>(2048 + 128 * i + static_cast<int>(1024.0 * d[i]));
  }
  const auto r = comanip::sensing::read_wrench(c, counts, Mat3f::Identity(), kGravity);
  for (int i = 0; i < 6; ++i) {
    double expected = 0.0;
    for (int j = 0; j < 6; ++j) expected += kCal[i][j] * d[j];
    EXPECT_NEAR(static_cast<double>(r.wrench_r(i)), expected, 2e-5) << "component " << i;
  }
  // gauge_volts is counts × volts_per_count.
  const Vec6f v = comanip::sensing::gauge_volts(c, counts);
  EXPECT_NEAR(static_cast<double>(v(0)), 2.25, 1e-6);
  EXPECT_NEAR(static_cast<double>(v(1)), 1.625, 1e-6);
}

// The carried weight as the sensor sees it, against the hand-computed wrenches of poses A and B.
TEST(FtSensor, CarriedWeightByHand) {
  const FtSensorConfig c = weight_config();
  expect_wrench_near(comanip::sensing::carried_weight_wrench(c, pose_a(), kGravity), kWeightA, 1e-6,
                     "pose A");
  expect_wrench_near(comanip::sensing::carried_weight_wrench(c, pose_b(), kGravity), kWeightB, 1e-6,
                     "pose B");
}

// Gauges that read exactly the carried weight (with the true bias configured) give ≈ 0 in pose A
// and, when the counts are regenerated for pose B, in pose B — to the quantisation bound
// ½ vpc max_i Σ_j |C_ij| (vpc = 3.3/4096 V: ≈ 0.011 N and ≈ 1.8e-4 N·m here).
TEST(FtSensor, WeightCompensationInEveryPose) {
  FtSensorConfig c = weight_config();
  c.bias_V = true_bias().cast<float>();
  const Vec6d bound = quantisation_bound(c.volts_per_count);
  EXPECT_LT(bound(0), 0.012);
  EXPECT_LT(bound(3), 2e-4);
  const GaugeCounts counts_a = synthesize_counts(kWeightA, true_bias(), c.volts_per_count);
  const GaugeCounts counts_b = synthesize_counts(kWeightB, true_bias(), c.volts_per_count);
  expect_wrench_near(comanip::sensing::read_wrench(c, counts_a, pose_a(), kGravity).wrench_r,
                     Vec6d::Zero(), bound, "pose A");
  expect_wrench_near(comanip::sensing::read_wrench(c, counts_b, pose_b(), kGravity).wrench_r,
                     Vec6d::Zero(), bound, "pose B");
}

// A tare taken in pose A recovers the true gauge offsets to half a count (it solves
// C (V_A − b) = weight(A)), so after rotating to pose B the unloaded sensor still reads ≈ 0: within
// twice the quantisation bound (counts rounded once at the tare, once at the reading).
TEST(FtSensor, TareInOnePoseHoldsInAnother) {
  FtSensorConfig c = weight_config();  // bias_V still the default 1.65 V: not the true offsets
  const GaugeCounts counts_a = synthesize_counts(kWeightA, true_bias(), c.volts_per_count);
  const auto tare = comanip::sensing::tare_bias(c, comanip::sensing::gauge_volts(c, counts_a),
                                                pose_a(), kGravity);
  ASSERT_TRUE(tare.ok);
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(static_cast<double>(tare.bias_V(i)), true_bias()(i),
                0.5 * static_cast<double>(c.volts_per_count) + 1e-5)
        << "gauge " << i;
  c.bias_V = tare.bias_V;
  const Vec6d bound = 2.0 * quantisation_bound(c.volts_per_count);
  const GaugeCounts counts_b = synthesize_counts(kWeightB, true_bias(), c.volts_per_count);
  expect_wrench_near(comanip::sensing::read_wrench(c, counts_b, pose_b(), kGravity).wrench_r,
                     Vec6d::Zero(), bound, "pose B after tare in A");

  // A real contact on top of the weight in pose B comes through, rotated into F_r: external
  // w = (1, 0, 0, 0, 0, 0.02) in F_B; Rx(90°) maps (x, y, z) to (x, −z, y), so in F_r it stays
  // (1, 0, 0) N and the moment (0, 0, 0.02) becomes (0, −0.02, 0).
  const Vec6d external = (Vec6d() << 1.0, 0.0, 0.0, 0.0, 0.0, 0.02).finished();
  const GaugeCounts loaded = synthesize_counts(kWeightB + external, true_bias(), c.volts_per_count);
  const Vec6d in_r = (Vec6d() << 1.0, 0.0, 0.0, 0.0, -0.02, 0.0).finished();
  expect_wrench_near(comanip::sensing::read_wrench(c, loaded, pose_b(), kGravity).wrench_r, in_r,
                     bound, "contact in pose B");
}

// Why the tare solves for the weight: a naive zero (bias = the volts at pose A, no weight model)
// reads 0 in pose A but, in pose B, the phantom W_B − W_A = (0, −2.943, 2.943) N, |f| = 2.943·√2 =
// 4.162 N, (0.08829, −0.02943, −0.02943) N·m in F_B — in F_r (x, y, z) → (x, −z, y): force
// (0, −2.943, −2.943), moment (0.08829, 0.02943, −0.02943). Far beyond the quantisation bound.
TEST(FtSensor, NaiveZeroReadsPhantomWrenchAfterRotation) {
  FtSensorConfig c = weight_config();
  c.carried_mass_kg = 0.0f;
  const GaugeCounts counts_a = synthesize_counts(kWeightA, true_bias(), c.volts_per_count);
  const GaugeCounts counts_b = synthesize_counts(kWeightB, true_bias(), c.volts_per_count);
  c.bias_V = comanip::sensing::gauge_volts(c, counts_a);
  const Vec6d bound = 2.0 * quantisation_bound(c.volts_per_count);
  expect_wrench_near(comanip::sensing::read_wrench(c, counts_a, pose_a(), kGravity).wrench_r,
                     Vec6d::Zero(), 1e-5, "naive zero, pose A");
  const Vec6f phantom = comanip::sensing::read_wrench(c, counts_b, pose_b(), kGravity).wrench_r;
  const Vec6d expected = (Vec6d() << 0.0, -2.943, -2.943, 0.08829, 0.02943, -0.02943).finished();
  expect_wrench_near(phantom, expected, bound, "naive zero, pose B");
  EXPECT_GT(static_cast<double>(phantom.head<3>().norm()), 4.0);
  EXPECT_GT(static_cast<double>(phantom.head<3>().norm()), 100.0 * bound(0));
}

// A singular calibration cannot be tared: ok = false and the old bias is kept.
TEST(FtSensor, TareRefusesSingularCalibration) {
  FtSensorConfig c = weight_config();
  c.calibration.row(5) = c.calibration.row(4);
  const auto tare = comanip::sensing::tare_bias(c, Vec6f::Constant(1.7f), pose_a(), kGravity);
  EXPECT_FALSE(tare.ok);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(tare.bias_V(i), c.bias_V(i));
}

// rotate_wrench with Rz(90°), which maps (x, y, z) to (−y, x, z): f = (1, 2, 3) → (−2, 1, 3),
// m = (0.1, −0.2, 0.3) → (0.2, 0.1, 0.3). And read_wrench applies the same rotation into F_r.
TEST(FtSensor, RotationIntoBaseFrame) {
  Vec6f w;
  w << 1.0f, 2.0f, 3.0f, 0.1f, -0.2f, 0.3f;
  const Vec6d expected = (Vec6d() << -2.0, 1.0, 3.0, 0.2, 0.1, 0.3).finished();
  expect_wrench_near(comanip::math::rotate_wrench(rot_z(kHalfPi), w), expected, 1e-6,
                     "rotate_wrench");

  // Identity calibration, 1/1024 V a count, bias 2 V: gauge k at 2048 + 1024 w_k reads w_k.
  // counts − 2048 = (1024, 512, 1536, 102, −205, 307) → w = (1, 0.5, 1.5, 0.099609375,
  // −0.2001953125, 0.2998046875) in F_i; Rz(90°) gives f = (−0.5, 1, 1.5) and
  // m = (0.2001953125, 0.099609375, 0.2998046875) in F_r.
  FtSensorConfig c;
  c.volts_per_count = 1.0f / 1024.0f;
  c.bias_V = Vec6f::Constant(2.0f);
  const GaugeCounts counts = {3072, 2560, 3584, 2150, 1843, 2355};
  const Vec6d w_r = (Vec6d() << -0.5, 1.0, 1.5, 0.2001953125, 0.099609375, 0.2998046875).finished();
  const auto r = comanip::sensing::read_wrench(c, counts, rot_z(kHalfPi), kGravity);
  EXPECT_FALSE(r.saturated);
  expect_wrench_near(r.wrench_r, w_r, 1e-5, "read_wrench in F_r");
}

// Rails: with full scale 4095 and a margin of 8, a gauge at ≤ 8 or ≥ 4087 counts is saturated; 9
// and 4086 are not; mid-scale is not. Any single gauge suffices, and read_wrench reports it.
TEST(FtSensor, GaugeSaturationAtEitherRail) {
  const FtSensorConfig c;  // adc_full_scale_counts 4095, rail_margin_counts 8
  EXPECT_FALSE(comanip::sensing::gauge_saturated(c, all_counts(2048)));
  for (int k = 0; k < 6; ++k) {
    for (const std::uint16_t rail :
         {std::uint16_t{0}, std::uint16_t{5}, std::uint16_t{8}, std::uint16_t{4087},
          std::uint16_t{4090}, std::uint16_t{4095}}) {
      GaugeCounts counts = all_counts(2048);
      at(counts, k) = rail;
      EXPECT_TRUE(comanip::sensing::gauge_saturated(c, counts)) << "gauge " << k << " at " << rail;
      EXPECT_TRUE(comanip::sensing::read_wrench(c, counts, Mat3f::Identity(), kGravity).saturated);
    }
    for (const std::uint16_t ok :
         {std::uint16_t{9}, std::uint16_t{100}, std::uint16_t{4000}, std::uint16_t{4086}}) {
      GaugeCounts counts = all_counts(2048);
      at(counts, k) = ok;
      EXPECT_FALSE(comanip::sensing::gauge_saturated(c, counts)) << "gauge " << k << " at " << ok;
    }
  }
}
