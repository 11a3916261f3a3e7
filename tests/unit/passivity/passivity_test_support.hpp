#pragma once
// Helpers of the passivity tests: a constant inertia, a one-point workspace and the scalar
// (n = 1) closed forms that the hand derivations of docs/passivity.md give. Plain functions only
// (the same sources run under a minimal runner on the target).
#include <cmath>
#include <complex>
#include <limits>

#include "firmware/passivity/passivity_check.hpp"

namespace passivity_test {

using namespace comanip::passivity;
using Cx = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

template <int n>
struct ConstantInertia {
  RealMatrix<n, double> M;
  RealMatrix<n, double> operator()(const RealVector<n, double>&) const { return M; }
};

// One configuration (M does not vary), the default frequency grid, no sampled data.
template <int n>
CheckOptions<n, double> one_point_options() {
  CheckOptions<n, double> o;
  o.workspace.count.fill(1);
  o.frequencies = FrequencyGrid<double>{1e-3, 1e6, 12};
  o.sampled = false;
  return o;
}

template <int n>
Report<n, double> check_constant(const LoopGains<n, double>& g, const RealMatrix<n, double>& M) {
  return check<n, double>(g, ConstantInertia<n>{M}, one_point_options<n>());
}

struct Scalar {
  double M, B, kp, ki, beta, wc;
  LoopGains<1, double> gains() const {
    LoopGains<1, double> g;
    g.beta = beta;
    g.kp(0, 0) = kp;
    g.ki(0, 0) = ki;
    g.damping(0, 0) = B;
    g.cutoff_rad_s(0) = wc;
    return g;
  }
  RealMatrix<1, double> inertia() const { return RealMatrix<1, double>::Constant(M); }

  // Re Y(jω) straight from the transfer functions (complex arithmetic, no congruence).
  double re_yu(double w) const {
    const Cx s(0.0, w);
    const Cx G = wc / (s + wc);
    return ((Cx(1.0) + beta * (1.0 + kp + ki / s) * G) / (M * s + B)).real();
  }
  double re_ye(double w) const {
    const Cx s(0.0, w);
    return ((1.0 + kp + ki / s) / (M * s + B)).real();
  }
  double re_yr(double w) const { return B / (B * B + w * w * M * M); }

  // Hand derivation (docs/passivity.md §3.2): with a = ω_c(1 + β(1+K_p)), k = βω_c K_i,
  //   Re Y_u(jω) = [ω²(B − βω_c(1+K_p)M) + ω_c²(1+β(1+K_p))B − βω_c K_i(B + ω_c M)]
  //                / [(ω² + ω_c²)(ω²M² + B²)],
  // so μ_u = Re Y_u / Re Y_r = [ω²(B − βω_c(1+K_p)M) + …] / [(ω² + ω_c²) B].
  double mu_u(double w) const {
    const double num = w * w * (B - beta * wc * (1.0 + kp) * M) + wc * wc * (1.0 + beta * (1.0 + kp)) * B -
                       beta * wc * ki * (B + wc * M);
    return num / ((w * w + wc * wc) * B);
  }
  double mu_u_low() const { return 1.0 + beta * (1.0 + kp) - beta * ki * (1.0 / wc + M / B); }
  double mu_u_high() const { return 1.0 - beta * wc * (1.0 + kp) * M / B; }
  // Re Y_e = [(1 + K_p)B − K_i M]/(B² + ω²M²): μ_e = 1 + K_p − K_i M/B at every ω.
  double mu_e() const { return 1.0 + kp - ki * M / B; }
};

}  // namespace passivity_test
