#pragma once
// The paper's three figures from a run's CSV, through gnuplot (Debian's gnuplot-nox):
//   fig5_beta.png     β against t
//   fig6_torques.png  the surgeon's, the organ's and the desired torque on one joint against t
//   fig7_error.png    the torque error ε_τ of every joint against t
// The gnuplot script is kept next to them (plots.gp) so a figure can be restyled by hand.
#include <string>

namespace comanip::sim {

struct PlotFiles {
  std::string beta, torques, error, script;
};

// Writes the script and runs gnuplot. Empty on success, else what went wrong.
std::string write_plots(const std::string& dir, const std::string& csv, const std::string& title, int joint,
                        PlotFiles* files = nullptr);

}  // namespace comanip::sim
