#include "host_tools/can/tool/param_names.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "firmware/can/can_params.hpp"
#include "firmware/law/rcm_law.hpp"

namespace comanip::can_tool {

static_assert(kJoints == law::RcmLaw::n, "the tool speaks for the board's arm");

std::string unit_for_joint(std::string_view table_unit, int joint) {
  const auto bar = table_unit.find(" | ");
  if (bar == std::string_view::npos) return std::string(table_unit);
  return std::string(joint == kJoints - 1 ? table_unit.substr(bar + 3) : table_unit.substr(0, bar));
}

namespace {
// Its name as this tool (and the DBC, host_tools/can/dbc_spec.cpp) writes it: "beta", "kp[1]".
std::string param_name(const can::ParamInfo& info) {
  if (info.spec == nullptr) return {};
  // The joint's number 1-4 (not the codec's index 0-3, can::param_display_name's): the one
  // numbering of the tool's commands, its CSV, the simulator and comanip-passivity.
  return info.joint < 0 ? std::string(info.spec->name) : fmt::format("{}[{}]", info.spec->name, info.joint + 1);
}
}  // namespace

const std::vector<ParamEntry>& param_table() {
  static const std::vector<ParamEntry> table = [] {
    std::vector<ParamEntry> t;
    const int count = can::param_count<kJoints>();
    for (int i = 0; i < count; ++i) {
      const can::ParamInfo info = can::param_info<kJoints>(i);
      t.push_back({info.index, param_name(info), unit_for_joint(info.spec->unit, info.joint), info.spec->min, info.spec->max,
                   info.joint, info.law_gain});
    }
    return t;
  }();
  return table;
}

const ParamEntry* find_param(std::string_view name) {
  for (const ParamEntry& p : param_table()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

const ParamEntry* find_param(std::uint8_t index) {
  for (const ParamEntry& p : param_table()) {
    if (p.index == index) return &p;
  }
  return nullptr;
}

std::string unknown_param_message(std::string_view name) {
  const std::string n(name);
  // "kp" or "kp1" for "kp[1]": the name of a per-joint gain without (or with a bad) joint.
  for (const ParamEntry& p : param_table()) {
    if (p.joint < 0) continue;
    const std::string base = p.name.substr(0, p.name.find('['));
    if (n.rfind(base, 0) == 0 && n.size() <= base.size() + 3) {
      return fmt::format("unknown parameter '{}': {} is per joint, write {}[1] .. {}[{}] (joints 1-{})", n, base,
                         base, base, kJoints, kJoints);
    }
  }
  return fmt::format("unknown parameter '{}' (run `comanip-can get all` for the names)", n);
}

std::string format_number(float value) { return fmt::format("{}", value); }

std::string format_value(const ParamEntry& p, float value) {
  if (p.unit == "1" || p.unit.empty()) return format_number(value);
  return fmt::format("{} {}", format_number(value), p.unit);
}

AssignmentParse parse_assignment(std::string_view text) {
  AssignmentParse r;
  const auto eq = text.find('=');
  if (eq == std::string_view::npos) {
    r.error = fmt::format("'{}' is not NAME=VALUE (e.g. kp[1]=2.5)", text);
    return r;
  }
  const std::string_view name = text.substr(0, eq);
  const std::string value(text.substr(eq + 1));
  const ParamEntry* p = find_param(name);
  if (p == nullptr) {
    r.error = unknown_param_message(name);
    return r;
  }
  const char* begin = value.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  // strtod takes "nan" and "inf": this tool never sends them (the board would refuse them, and a
  // typo should not reach the board).
  if (end == begin || !std::isfinite(v) || std::fabs(v) > 3.4e38) {
    r.error = fmt::format("{}: '{}' is not a finite number", p->name, value);
    return r;
  }
  std::string_view rest(end);
  while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
  if (!rest.empty() && !(rest == p->unit && p->unit != "1")) {
    r.error = fmt::format("{}: '{}' is not a number in {} (this tool takes SI values in the table's unit and "
                          "converts nothing: write {}=NUMBER)",
                          p->name, value, p->unit == "1" ? "no unit" : p->unit, p->name);
    return r;
  }
  r.assignment = Assignment{p, static_cast<float>(v)};
  return r;
}

AssignmentsParse parse_assignments(const std::vector<std::string>& words) {
  AssignmentsParse r;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w.find('=') != std::string::npos) {
      AssignmentParse a = parse_assignment(w);
      if (!a.assignment) return {{}, a.error};
      r.assignments.push_back(*a.assignment);
      continue;
    }
    // NAME VALUE [UNIT]: the name must be known, the value a word of its own.
    const ParamEntry* p = find_param(w);
    if (p == nullptr) return {{}, unknown_param_message(w)};
    if (i + 1 >= words.size() || words[i + 1].find('=') != std::string::npos) {
      return {{}, fmt::format("{}: no value given (write `set {} VALUE` or `set {}=VALUE`)", p->name, p->name, p->name)};
    }
    std::string text = w + "=" + words[++i];
    if (i + 1 < words.size() && p->unit != "1" && words[i + 1] == p->unit) text += words[++i];
    AssignmentParse a = parse_assignment(text);
    if (!a.assignment) return {{}, a.error};
    r.assignments.push_back(*a.assignment);
  }
  return r;
}

}  // namespace comanip::can_tool
