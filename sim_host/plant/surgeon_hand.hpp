#pragma once
// The surgeon's hand on the handle (docs/simulation.md): an impedance that tracks an intended handle
// motion, F = K (x_i − x_O2) + D (ẋ_i − ẋ_O2), with the hand's mass riding on the handle (the plant
// adds it to the arm's inertia at O2), plus an optional constant push, plus physiological tremor
// (8–12 Hz, 50–200 µm RMS) added to the intended motion, and optionally a constant pure moment.
// The intended motion is the waypoints' polyline plus slow sines (a surgeon's voluntary motion,
// 0.5–2 Hz: what the feel's transparency figures are measured on, docs/feel.md). A stiff hand holds the handle where the
// surgeon intends, so what the surgeon keeps constant is the instrument's position — hence the
// organ's indentation and torque — while the force it takes follows from the law.
#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace comanip::sim {

struct HandWaypoint {
  double t_s;
  Eigen::Vector3d offset_m;  // intended handle position relative to where it started
};

// A sine on the intended position: A sin(2π f (t − start)) along a unit direction, from start on
// (before it, nothing). It starts at a zero crossing, so the intended position is continuous.
struct HandSine {
  double amplitude_m = 0.0;
  double frequency_Hz = 1.0;
  double start_s = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // in F_r, unit length
};

struct SurgeonParams {
  // The hand takes the handle at this time; before it nothing touches the handle (the board's
  // tare, at bring-up, is taken with the instrument free, as on the bench).
  double grasp_time_s = -1e300;
  double stiffness_N_per_m = 3000.0;
  double damping_Ns_per_m = 15.0;
  double mass_kg = 0.3;  // the part of the hand that moves with the handle
  // Intended motion: straight-line interpolation between waypoints (held after the last).
  std::vector<HandWaypoint> waypoints{};
  std::vector<HandSine> sines{};  // added to the waypoints' motion
  // A push on the handle on top of the impedance (N, in F_r): a force-controlled surgeon is
  // stiffness 0 with a push.
  Eigen::Vector3d push_N = Eigen::Vector3d::Zero();
  // A pure moment of the hand on the handle (N·m, in F_r), on top of its force: the surgeon
  // twisting the instrument or levering it with the wrist. A couple, so the same about every
  // point: its joint torques are J_ωᵀ m (each revolute joint takes m along its axis, the
  // insertion none), and sensor 2 measures it with the force.
  Eigen::Vector3d moment_Nm = Eigen::Vector3d::Zero();
  // Tremor: a sinusoid along a direction (intended-motion frame, F_r).
  double tremor_rms_m = 0.0;
  double tremor_frequency_Hz = 10.0;
  Eigen::Vector3d tremor_direction = Eigen::Vector3d::UnitX();
};

struct HandTarget {
  Eigen::Vector3d position_m, velocity_mps;
};

// Intended handle position and velocity at time t (relative offsets added to `start`).
inline HandTarget hand_target(const SurgeonParams& s, const Eigen::Vector3d& start, double t) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  const auto& w = s.waypoints;
  if (!w.empty()) {
    if (t <= w.front().t_s) {
      x = w.front().offset_m;
    } else if (t >= w.back().t_s) {
      x = w.back().offset_m;
    } else {
      for (std::size_t i = 1; i < w.size(); ++i) {
        if (t < w[i].t_s) {
          const double span = w[i].t_s - w[i - 1].t_s;
          const double a = (t - w[i - 1].t_s) / span;
          x = (1.0 - a) * w[i - 1].offset_m + a * w[i].offset_m;
          v = (w[i].offset_m - w[i - 1].offset_m) / span;
          break;
        }
      }
    }
  }
  constexpr double kTwoPi = 6.28318530717958647692;
  for (const HandSine& m : s.sines) {
    if (t < m.start_s) continue;
    const double w_m = kTwoPi * m.frequency_Hz;
    x += m.amplitude_m * std::sin(w_m * (t - m.start_s)) * m.direction;
    v += m.amplitude_m * w_m * std::cos(w_m * (t - m.start_s)) * m.direction;
  }
  if (s.tremor_rms_m > 0.0) {
    const double amplitude = s.tremor_rms_m * std::sqrt(2.0);  // RMS of a sinusoid is A/√2
    const double w_t = kTwoPi * s.tremor_frequency_Hz;
    x += amplitude * std::sin(w_t * t) * s.tremor_direction;
    v += amplitude * w_t * std::cos(w_t * t) * s.tremor_direction;
  }
  return {start + x, v};
}

// The hand's force on the handle (N, F_r), without its inertia (the plant carries that).
inline Eigen::Vector3d hand_force(const SurgeonParams& s, const HandTarget& target, const Eigen::Vector3d& handle_m,
                                  const Eigen::Vector3d& handle_velocity) {
  return s.stiffness_N_per_m * (target.position_m - handle_m) +
         s.damping_Ns_per_m * (target.velocity_mps - handle_velocity) + s.push_N;
}

}  // namespace comanip::sim
