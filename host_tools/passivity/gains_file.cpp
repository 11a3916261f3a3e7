#include "host_tools/passivity/gains_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <toml++/toml.h>
#include <type_traits>

#include "firmware/law/law_config_fields.hpp"

namespace comanip::host {

namespace {

using Joint = std::array<float, 4>;

std::string where(const std::string& path, const toml::source_region& src) {
  std::ostringstream s;
  s << path << ":" << src.begin.line;
  return s.str();
}

std::optional<double> number(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

// A per-joint value: a number (all joints), a list of 4 numbers, or, if `full` is given, a 4×4
// list of lists. Empty on success.
std::string joint_value(const std::string& path, const std::string& key, const toml::node& n, Joint& out,
                        std::optional<Eigen::Matrix4d>* full) {
  const std::string at = where(path, n.source()) + ": key '" + key + "': ";
  if (const auto v = number(n)) {
    if (!std::isfinite(*v)) return at + "not a finite number";
    out.fill(static_cast<float>(*v));
    if (full) full->reset();
    return {};
  }
  const toml::array* a = n.as_array();
  const std::string expected =
      full ? "expected a number, a list of 4 numbers or a 4x4 list of lists of numbers"
           : "expected a number or a list of 4 numbers";
  if (!a) return at + expected;
  if (a->size() != 4) return at + expected + " (got a list of " + std::to_string(a->size()) + ")";
  if (full && (*a)[0].is_array()) {
    Eigen::Matrix4d m;
    for (std::size_t r = 0; r < 4; ++r) {
      const toml::array* row = (*a)[r].as_array();
      if (!row || row->size() != 4) return at + "row " + std::to_string(r + 1) + ": expected a list of 4 numbers";
      for (std::size_t c = 0; c < 4; ++c) {
        const auto v = number((*row)[c]);
        if (!v) return at + "row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) + ": not a number";
        if (!std::isfinite(*v)) return at + "row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) + ": not a finite number";
        m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = *v;
      }
    }
    for (std::size_t j = 0; j < 4; ++j) out[j] = static_cast<float>(m(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)));
    *full = m;
    return {};
  }
  for (std::size_t j = 0; j < 4; ++j) {
    const auto v = number((*a)[j]);
    if (!v) return where(path, (*a)[j].source()) + ": key '" + key + "': element " + std::to_string(j + 1) + " is not a number";
    if (!std::isfinite(*v)) return where(path, (*a)[j].source()) + ": key '" + key + "': element " + std::to_string(j + 1) + " is not a finite number";
    out[j] = static_cast<float>(*v);
  }
  if (full) full->reset();
  return {};
}

std::string scalar_value(const std::string& path, const std::string& key, const toml::node& n, float& out) {
  const auto v = number(n);
  if (!v) return where(path, n.source()) + ": key '" + key + "': expected a number";
  if (!std::isfinite(*v)) return where(path, n.source()) + ": key '" + key + "': not a finite number";
  out = static_cast<float>(*v);
  return {};
}

// A top-level key another tool reads from the same file (docs/scenarios.md, "One file for the
// three tools"): the simulator's scenario tables, and the board's configuration that
// `comanip-can load-config` loads (its top-level fields and [arm], [sensor1], [sensor2],
// [[encoders]], [[motors]]). This tool analyses the reference arm: it reads none of them.
bool other_tools_key(const std::string& k) {
  for (const char* t : {"scenario", "plant", "organ", "surgeon", "beta_schedule"})
    if (k == t) return true;
  bool config = false;
  law::walk_config_fields([&](const law::ConfigField& f, auto) {
    config = config || k == (f.group[0] != '\0' ? f.group : f.name);
  });
  return config;
}

}  // namespace

passivity::LoopGains<4, double> PassivityInput::loop_gains() const {
  passivity::LoopGains<4, double> g = passivity::loop_gains<4, double>(params.gains);
  if (kp_full) g.kp = *kp_full;
  if (ki_full) g.ki = *ki_full;
  if (damping_full) g.damping = *damping_full;
  return g;
}

std::string load_gains_file(const std::string& path, PassivityInput& in) {
  toml::table doc;
  try {
    doc = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path;
    if (e.source().begin.line > 0) s << ":" << e.source().begin.line << ":" << e.source().begin.column;
    s << ": " << e.description();
    return s.str();
  }
  auto& g = in.params.gains;
  auto& c = in.params.config;
  for (auto&& [key, node] : doc) {
    const std::string k(key.str());
    if (other_tools_key(k)) continue;
    if (k == "config")
      return where(path, key.source().begin.line ? key.source() : node.source()) +
             ": key 'config': the rates' table is [controller] (control_rate_Hz, velocity_cutoff_Hz), as in a "
             "scenario";
    if (k == "gains" || k == "controller") {
      const toml::table* t = node.as_table();
      if (!t) return where(path, node.source()) + ": key '" + k + "': expected a table [" + k + "]";
      for (auto&& [sub, value] : *t) {
        const std::string s(sub.str());
        const std::string name = k + "." + s;
        std::string err;
        if (k == "gains") {
          // The law's gains (COMANIP_LAW_GAINS), by name; K_p, K_i and B may also be full matrices.
          bool known = false;
          std::string names;
          // A reference to the binding, for the lambda (clang before 16 cannot capture a binding).
          const toml::node& value_node = value;
          law::for_each_gain_member<4>(g, [&](const law::GainSpec& spec, auto& member) {
            names += std::string(names.empty() ? "" : ", ") + spec.name;
            if (known || s != spec.name) return;
            known = true;
            if constexpr (std::is_same_v<std::remove_cvref_t<decltype(member)>, float>) {
              err = scalar_value(path, name, value_node, member);
            } else {
              std::optional<Eigen::Matrix4d>* full = &spec == &law::kKpSpec        ? &in.kp_full
                                                    : &spec == &law::kKiSpec      ? &in.ki_full
                                                    : &spec == &law::kDampingSpec ? &in.damping_full
                                                                                  : nullptr;
              err = joint_value(path, name, value_node, member, full);
            }
          });
          if (!known)
            err = where(path, sub.source().begin.line ? sub.source() : value.source()) + ": unknown key '" + name +
                  "' (known: " + names + ")";
        } else {
          // [controller]: the loop's rates, as a scenario's [controller] gives them.
          if (s == "control_rate_Hz") err = scalar_value(path, name, value, c.control_rate_Hz);
          else if (s == "velocity_cutoff_Hz") err = scalar_value(path, name, value, c.velocity_cutoff_Hz);
          else
            err = where(path, sub.source().begin.line ? sub.source() : value.source()) + ": unknown key '" + name +
                  "' (known: control_rate_Hz, velocity_cutoff_Hz)";
        }
        if (!err.empty()) return err;
      }
    } else {
      return where(path, key.source().begin.line ? key.source() : node.source()) + ": unknown key '" + k +
             "' (known tables: [gains], [controller]; and the simulator's and comanip-can load-config's, "
             "which this tool does not read)";
    }
  }
  // The rate's ticks follow the rate (the analysis does not use them).
  c.tick_rate_Hz = c.control_rate_Hz;
  return {};
}

std::string parse_joint_list(const std::string& text, const char* what, Joint& out) {
  std::vector<double> values;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || errno == ERANGE)
      return std::string("--") + what + ": '" + item + "' is not a number";
    if (!std::isfinite(v)) return std::string("--") + what + ": '" + item + "' is not a finite number";
    values.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (values.size() == 1) {
    out.fill(static_cast<float>(values[0]));
  } else if (values.size() == 4) {
    for (std::size_t j = 0; j < 4; ++j) out[j] = static_cast<float>(values[j]);
  } else {
    return std::string("--") + what + ": expected 1 or 4 comma-separated values, got " + std::to_string(values.size());
  }
  return {};
}

std::string check_ranges(const PassivityInput& in) {
  const law::ParamError e = law::validate(in.params);
  if (!e) return {};
  // A gain's joint counted from 1, as this tool's reports and comanip-can count them ("damping[3]"
  // is the roll's, "damping[4]" the insertion's); a configuration field by the walk's dotted name.
  char name[96];
  if (e.group[0] == '\0' && e.joint >= 0) {
    law::format_dotted_name("", e.joint + 1, e.name, -1, -1, name);
  } else {
    law::format_error_name(e, name);
  }
  std::ostringstream s;
  s << name << ": " << law::describe(e.code);
  bool spec_found = false;
  law::for_each_gain<4>(in.params.gains, [&](const law::GainSpec& spec, const auto& value, int joint) {
    if (spec_found || e.group[0] != '\0' || std::string(spec.name) != e.name || joint != e.joint) return;
    spec_found = true;
    const std::string unit = std::string(spec.unit) == "1" ? "" : std::string(" ") + spec.unit;
    s << " (" << value << unit << "; range [" << spec.min << ", " << spec.max << "])";
  });
  if (e.code == law::ParamErrorCode::kInconsistent && std::string(e.name) == law::kCutoffSpec.name)
    s << ", must stay below control_rate_Hz / 20";
  return s.str();
}

}  // namespace comanip::host
