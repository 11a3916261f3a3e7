// comanip-core-demo: the law closing its loop on the minimal plant, in simulated time, through the
// paper's β switch (section 4.2: β = 1, then 0.5 at t = 10 s). The surgeon holds the handle on an
// intended point through a stiff hand, so the instrument's indentation of the organ — hence the
// organ's torque — is what the surgeon keeps; after the switch the organ's torque stays and the
// surgeon's doubles (eq. 7). Prints a summary, writes a CSV at 1 kHz and three PNG plots (the
// paper's Figures 5–7: β, torques, torque error) through gnuplot.
//
// This is the core's demo; the full simulator (its own plant, scenarios, comanip-sim) is the
// Host-simulation issue's.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/minimal_plant/loop_rig.hpp"

namespace {

using namespace comanip;

struct Options {
  std::string out_dir = "out/core_demo";
  double duration_s = 20.0;
  double switch_s = 10.0;
  float beta_before = 1.0f;
  float beta_after = 0.5f;
  bool plots = true;
};

struct PhaseStats {
  // Averages over the last 2 s before the phase ends (steady state).
  Eigen::Vector4d tau_s = Eigen::Vector4d::Zero(), tau_e = Eigen::Vector4d::Zero();
  double eps_sq = 0.0;
  long n = 0;
};

int write_plots(const std::filesystem::path& dir) {
  const auto gp = dir / "plots.gp";
  std::ofstream f(gp);
  f << "set datafile separator ','\n"
       "set terminal pngcairo size 1000,420 font ',10'\n"
       "set grid\nset key outside right\nset xlabel 't (s)'\n"
       "set output '" << (dir / "fig5_beta.png").string() << "'\n"
       "set title 'Figure 5: force-feedback gain {/Symbol b}'\nset ylabel '{/Symbol b}'\nset yrange [0:1.1]\n"
       "plot '" << (dir / "signals.csv").string() << "' using 1:2 with lines lw 2 title '{/Symbol b}'\n"
       "set autoscale y\n"
       "set output '" << (dir / "fig6_torques.png").string() << "'\n"
       "set title 'Figure 6: pitch-joint torques (joint 2)'\nset ylabel 'N.m'\n"
       "plot '" << (dir / "signals.csv").string() << "' using 1:4 with lines title '{/Symbol t}_s surgeon', "
       "'' using 1:8 with lines title '{/Symbol t}_e organ', '' using 1:12 with lines title '{/Symbol t}_d desired'\n"
       "set output '" << (dir / "fig7_error.png").string() << "'\n"
       "set title 'Figure 7: torque error {/Symbol e}_{/Symbol t} = {/Symbol t}_d - {/Symbol t}_e'\nset ylabel 'N.m'\n"
       "plot '" << (dir / "signals.csv").string() << "' using 1:15 with lines title 'joint 1', '' using 1:16 with lines title 'joint 2', "
       "'' using 1:17 with lines title 'joint 3', '' using 1:18 with lines title 'joint 4 (N)'\n";
  f.close();
  const std::string cmd = "gnuplot '" + gp.string() + "'";
  return std::system(cmd.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"comanip core demo: the paper's beta switch on the minimal plant, in simulated time"};
  app.add_option("--out", o.out_dir, "output directory")->capture_default_str();
  app.add_option("--duration", o.duration_s, "simulated seconds")->check(CLI::Range(1.0, 600.0))->capture_default_str();
  app.add_option("--switch-at", o.switch_s, "time of the beta switch (s)")->check(CLI::Range(0.0, 600.0))->capture_default_str();
  app.add_option("--beta-before", o.beta_before, "beta before the switch")->check(CLI::Range(0.01, 1.0))->capture_default_str();
  app.add_option("--beta-after", o.beta_after, "beta after the switch")->check(CLI::Range(0.01, 1.0))->capture_default_str();
  app.add_flag("!--no-plots", o.plots, "do not run gnuplot");
  CLI11_PARSE(app, argc, argv);
  if (o.switch_s >= o.duration_s) {
    std::fprintf(stderr, "comanip-core-demo: --switch-at (%g s) must come before the end (%g s)\n", o.switch_s, o.duration_s);
    return 2;
  }

  auto params = law::reference_rcm_params();
  params.gains.beta = o.beta_before;
  auto plant = sim::plant_for(params);
  const sim::Vec4d q0(0.1, 0.2, 0.0, 0.08);
  const arm::RcmArm4<double> model(plant.arm);
  const auto k0 = model.kinematics(q0);
  // Organ: soft tissue, 600 N/m, at rest where the tip starts.
  plant.organ_rest_point_m = k0.tip_m;
  plant.organ_stiffness_N_per_m = 600.0;
  plant.organ_damping_Ns_per_m = 1.0;
  // Surgeon: a stiff hand (5 kN/m) that moves the handle, over the first 2 s, 4 mm further in along
  // the axis and 7 mm aside, then holds it there: the tip indents the organ and stays.
  plant.hand_stiffness_N_per_m = 5000.0;
  plant.hand_damping_Ns_per_m = 20.0;
  const Eigen::Vector3d handle_start = k0.tip_m - k0.o2_to_o1_m;
  const Eigen::Vector3d handle_motion = 0.004 * k0.axis + Eigen::Vector3d(0.006, 0.004, 0.0);
  const double approach_s = 2.0;
  plant.hand_point_m = handle_start;

  sim::LoopRig<law::RcmLaw> rig(params, plant, q0);
  const std::filesystem::path dir(o.out_dir);
  std::filesystem::create_directories(dir);
  std::ofstream csv(dir / "signals.csv");
  csv << "t_s,beta,tau_s1,tau_s2,tau_s3,tau_s4,tau_e1,tau_e2,tau_e3,tau_e4,tau_d1,tau_d2,tau_d3,tau_d4,"
         "eps1,eps2,eps3,eps4,q1,q2,q3,q4,status\n";

  const long steps_per_ms = static_cast<long>(std::lround(1e-3 / rig.period_s()));
  const long total = static_cast<long>(std::lround(o.duration_s / rig.period_s()));
  const long switch_step = static_cast<long>(std::lround(o.switch_s / rig.period_s()));
  PhaseStats phase[2];
  std::uint32_t status_seen = 0;
  for (long k = 0; k < total; ++k) {
    if (k == switch_step) {
      auto p = params;
      p.gains.beta = o.beta_after;
      if (rig.law().stage(p) || !rig.law().commit()) {
        std::fprintf(stderr, "comanip-core-demo: the law refused beta = %g\n", static_cast<double>(o.beta_after));
        return 1;
      }
    }
    const double t_s = static_cast<double>(k) * rig.period_s();
    const double progress = t_s >= approach_s ? 1.0 : 0.5 - 0.5 * std::cos(3.14159265358979 * t_s / approach_s);
    rig.plant().params().hand_point_m = handle_start + progress * handle_motion;
    const auto out = rig.step();
    const auto& t = out.telemetry;
    status_seen |= t.status;
    const double time_s = static_cast<double>(k + 1) * rig.period_s();
    const int ph = k < switch_step ? 0 : 1;
    const double phase_end = ph == 0 ? o.switch_s : o.duration_s;
    if (time_s > phase_end - 2.0) {
      const Eigen::Vector4d ts = rig.plant().true_tau_s(), te = rig.plant().true_tau_e();
      phase[ph].tau_s += ts;
      phase[ph].tau_e += te;
      for (std::size_t j = 0; j < 4; ++j) phase[ph].eps_sq += static_cast<double>(t.eps[j] * t.eps[j]);
      ++phase[ph].n;
    }
    if ((k + 1) % steps_per_ms == 0) {
      csv << time_s << ',' << t.beta;
      for (const auto* a : {&t.tau_s, &t.tau_e, &t.tau_d, &t.eps, &t.q})
        for (const float v : *a) csv << ',' << v;
      csv << ',' << t.status << '\n';
    }
  }
  csv.close();

  std::printf("comanip core demo: %.0f s simulated at %.0f Hz, beta %.2f -> %.2f at t = %.1f s\n", o.duration_s,
              1.0 / rig.period_s(), static_cast<double>(o.beta_before), static_cast<double>(o.beta_after), o.switch_s);
  std::printf("steady state (last 2 s of each phase, true plant torques):\n");
  std::printf("  joint | beta | tau_s (surgeon) | tau_e (organ) | tau_e/tau_s\n");
  for (int ph = 0; ph < 2; ++ph) {
    const double beta = static_cast<double>(ph == 0 ? o.beta_before : o.beta_after);
    const Eigen::Vector4d ts = phase[ph].tau_s / static_cast<double>(phase[ph].n);
    const Eigen::Vector4d te = phase[ph].tau_e / static_cast<double>(phase[ph].n);
    for (int j = 0; j < 4; ++j) {
      // A sensor count is ~10 mN: through a ~0.1 m lever, ~1 mN·m. Ratios of smaller torques are noise.
      const bool resolved = std::fabs(ts(j)) > 0.01;
      std::printf("  %5d | %4.2f | %+15.4f | %+13.4f | ", j + 1, beta, ts(j), te(j));
      if (resolved) std::printf("%+.3f\n", te(j) / ts(j));
      else std::printf("(below 10x sensor resolution)\n");
    }
  }
  const Eigen::Vector4d te0 = phase[0].tau_e / static_cast<double>(phase[0].n);
  const Eigen::Vector4d te1 = phase[1].tau_e / static_cast<double>(phase[1].n);
  const Eigen::Vector4d ts0 = phase[0].tau_s / static_cast<double>(phase[0].n);
  const Eigen::Vector4d ts1 = phase[1].tau_s / static_cast<double>(phase[1].n);
  std::printf("after the switch: organ torque kept at %.1f %% (pitch joint), surgeon torque x%.2f (expected x%.2f)\n",
              100.0 * te1(1) / te0(1), ts1(1) / ts0(1), static_cast<double>(o.beta_before / o.beta_after));
  std::printf("status bits seen: 0x%x\n", status_seen);
  std::printf("signals: %s\n", (dir / "signals.csv").string().c_str());
  if (o.plots) {
    if (write_plots(dir) != 0) {
      std::fprintf(stderr, "comanip-core-demo: gnuplot failed (is gnuplot-nox installed?)\n");
      return 3;
    }
    std::printf("plots:   %s, %s, %s\n", (dir / "fig5_beta.png").string().c_str(),
                (dir / "fig6_torques.png").string().c_str(), (dir / "fig7_error.png").string().c_str());
  }
  return 0;
}
