#pragma once
// The inputs of comanip-passivity: a gain set (the firmware's Gains<4>, or full matrices for K_p,
// K_i, B) and the two loop rates, from a TOML file and/or the command line, on top of
// reference_rcm_params(). Errors are returned as a message naming the file, the line and the key.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "firmware/passivity/rcm_passivity.hpp"

namespace comanip::host {

struct PassivityInput {
  passivity::RcmLawParams params;  // the gains and the hardware (reference hardware)
  // Full (non-diagonal) matrices from a file, which the firmware's diagonal gains cannot hold.
  std::optional<Eigen::Matrix4d> kp_full, ki_full, damping_full;
  // The analysis' view of the set.
  passivity::LoopGains<4, double> loop_gains() const;
};

// Reads `path` into `in` (keys present override what `in` holds). Empty on success, else the
// message. Schema (docs in host_tools/README.md):
//   [gains]  every gain of the law's list (COMANIP_LAW_GAINS, firmware/law/law_params.hpp) by
//            its name; per-joint values: one number for all joints, a list of 4, or for kp, ki,
//            damping a 4×4 list of lists
//   [controller] control_rate_Hz, velocity_cutoff_Hz
// The tables other tools read from the same file (a scenario's, the board's configuration) are
// left alone; anything else is refused (docs/scenarios.md, "One file for the three tools").
std::string load_gains_file(const std::string& path, PassivityInput& in);

// "1,1,0.1,10" or "5": one value for all joints or one per joint. Empty on success.
std::string parse_joint_list(const std::string& text, const char* what, std::array<float, 4>& out);

// The firmware's checks (law::validate): empty if the set is valid, else the parameter (a gain's
// joint counted from 1), the reason and, for a gain, its value and range.
std::string check_ranges(const PassivityInput& in);

}  // namespace comanip::host
