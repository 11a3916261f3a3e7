#pragma once
// The paper's three figures from a run's CSV, through gnuplot (Debian's gnuplot-nox):
//   fig5_beta.png     β against t
//   fig6_torques.png  the surgeon's, the organ's and the desired torque against t, a panel a joint
//   fig7_error.png    the torque error ε_τ against t, a panel a joint
// (joint 1..4: that joint alone in both; 0: all four).
// The gnuplot script is kept next to them (plots.gp) so a figure can be restyled by hand.
#include <string>

namespace comanip::sim {

struct PlotFiles {
  std::string beta, torques, error, script;
};

// gnuplot's single-quoted string of s (a quote doubled): for paths inside a script.
std::string gnuplot_quoted(const std::string& s);
// Runs gnuplot on a script file. Empty on success, else what went wrong.
std::string run_gnuplot(const std::string& script);

// Writes the script and runs gnuplot. Empty on success, else what went wrong.
std::string write_plots(const std::string& dir, const std::string& csv, const std::string& title, int joint,
                        PlotFiles* files = nullptr);

}  // namespace comanip::sim
