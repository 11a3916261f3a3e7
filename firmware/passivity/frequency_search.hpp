#pragma once
// The sweep's search in frequency (passivity_check.hpp): the worst point so far (Tracker), the
// golden-section refinement of a minimum between two grid frequencies, and the bisection of a
// sign change (where the sampled-data margin first turns negative). Both work in log ω.
#include <cmath>
#include <limits>

namespace comanip::passivity {

namespace detail {

template <class S>
struct Tracker {
  S value = std::numeric_limits<S>::infinity();  // the worst μ at the grid's configurations
  S bound = std::numeric_limits<S>::infinity();  // the worst μ − δ (δ: what M does between them)
  S omega = S(0);
  int config = 0;  // where (index in the workspace grid; M is evaluated again when needed)
  int k = -1;      // index in the frequency grid
  bool nan = false;  // a point gave NaN (overflow): the port is then not passive
  void offer(S v, S delta, S w, int c, int kk) {
    if (!(v == v)) nan = true;
    if (v - delta < bound) bound = v - delta;
    if (v < value) {
      value = v;
      omega = w;
      config = c;
      k = kk;
    }
  }
};

// Golden-section search for the minimum of f over log ω ∈ [log a, log b]. f returns μ and sets
// the δ of that frequency; the tracker takes the best point.
template <class S, class F>
void golden_minimum(S a, S b, int iterations, F&& f, S* best_omega, S* best_value, S* best_bound) {
  const S r = S(0.6180339887498949);
  S x0 = std::log(a), x3 = std::log(b);
  S x1 = x3 - r * (x3 - x0), x2 = x0 + r * (x3 - x0);
  S d1 = S(0), d2 = S(0);
  S f1 = f(std::exp(x1), &d1), f2 = f(std::exp(x2), &d2);
  auto keep = [&](S x, S fx, S dx) {
    if (fx - dx < *best_bound) *best_bound = fx - dx;
    if (fx < *best_value) {
      *best_value = fx;
      *best_omega = std::exp(x);
    }
  };
  keep(x1, f1, d1);
  keep(x2, f2, d2);
  for (int i = 0; i < iterations; ++i) {
    if (f1 < f2) {
      x3 = x2;
      x2 = x1;
      f2 = f1;
      x1 = x3 - r * (x3 - x0);
      f1 = f(std::exp(x1), &d1);
      keep(x1, f1, d1);
    } else {
      x0 = x1;
      x1 = x2;
      f1 = f2;
      x2 = x0 + r * (x3 - x0);
      f2 = f(std::exp(x2), &d2);
      keep(x2, f2, d2);
    }
  }
}

// Bisection in log ω for the first sign change of f (f(a) ≥ −tol, f(b) < −tol).
template <class S, class F>
S crossing(S a, S b, S tol, int iterations, F&& f) {
  S la = std::log(a), lb = std::log(b);
  for (int i = 0; i < iterations; ++i) {
    const S m = S(0.5) * (la + lb);
    if (f(std::exp(m)) < -tol)
      lb = m;
    else
      la = m;
  }
  return std::exp(la);
}

}  // namespace detail

}  // namespace comanip::passivity
