#include "host_tools/can/tool/config_file.hpp"

#include <fmt/format.h>

#include <cfloat>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <toml++/toml.h>
#include <vector>

#include "firmware/law/rcm_law.hpp"

namespace comanip::can_tool {

namespace {

std::string dotted(const law::ConfigField& f) {
  char name[96];
  law::format_field_name(f, name);
  return name;
}

struct Expected {
  std::size_t index = 0;  // among the loaded fields, in the walk's order
  law::FieldType type = law::FieldType::kF32;
  bool seen = false;
};

struct Reader {
  const std::string& file;
  std::map<std::string, Expected> expected;
  std::vector<double> values;
  std::string error;

  explicit Reader(const std::string& name) : file(name) {
    law::RcmConfig c{};
    law::for_each_config_field(c, [&](const law::ConfigField& f, auto& v) {
      if (f.role != law::FieldRole::kLoaded) return;
      expected[dotted(f)] = {values.size(), law::field_type_of<std::remove_cvref_t<decltype(v)>>(), false};
      values.push_back(0.0);
    });
  }

  void fail(const toml::node& n, const std::string& key, const std::string& what) {
    if (error.empty()) error = fmt::format("{}:{}: key '{}': {}", file, n.source().begin.line, key, what);
  }
  // Some expected field lies under `path` (it is a table or a list in the schema).
  bool is_container(const std::string& path) const {
    for (const std::string sep : {".", "["}) {
      const auto it = expected.lower_bound(path + sep);
      if (it != expected.end() && it->first.compare(0, path.size() + 1, path + sep) == 0) return true;
    }
    return false;
  }
  static bool is_tare(const std::string& path) {
    return path.rfind("sensor1.bias_V", 0) == 0 || path.rfind("sensor2.bias_V", 0) == 0;
  }

  void unknown(const toml::node& n, const std::string& path) {
    if (is_tare(path)) {
      fail(n, path, "the sensors' biases are set by the board's tare (`comanip-can tare`), not by the file");
      return;
    }
    // An element past a list's end, or one index too many.
    std::string base = path;
    // A quoted key may end in ']' with no '[' before it ('a]' = 1): no index to strip then.
    while (!base.empty() && base.back() == ']' && base.rfind('[') != std::string::npos) {
      base.erase(base.rfind('['));
      if (expected.count(base) != 0u) {
        fail(n, path, fmt::format("'{}' is a number, not a list", base));
        return;
      }
      if (is_container(base)) {
        fail(n, path, fmt::format("no such element: out of the shape of '{}' (see `comanip-can config-template`)", base));
        return;
      }
    }
    if (error.empty()) error = fmt::format("{}:{}: unknown key '{}'", file, n.source().begin.line, path);
  }

  void leaf(const toml::node& n, const std::string& path) {
    const auto it = expected.find(path);
    if (it == expected.end()) {
      if (is_container(path)) {
        fail(n, path, "expected a list or a table (see `comanip-can config-template`)");
      } else {
        unknown(n, path);
      }
      return;
    }
    Expected& e = it->second;
    e.seen = true;
    double v = 0.0;
    if (e.type == law::FieldType::kF32) {
      if (const auto* i = n.as_integer()) {
        v = static_cast<double>(i->get());
      } else if (const auto* f = n.as_floating_point()) {
        v = f->get();
      } else {
        fail(n, path, "expected a number");
        return;
      }
      if (!std::isfinite(v)) {
        fail(n, path, "not a finite number");
        return;
      }
      if (std::fabs(v) > static_cast<double>(FLT_MAX)) {
        fail(n, path, "out of the float32 range");
        return;
      }
    } else {
      const auto* i = n.as_integer();
      const std::int64_t max = e.type == law::FieldType::kU16 ? 65535 : 255;
      if (i == nullptr) {
        fail(n, path, fmt::format("expected an integer 0..{}", max));
        return;
      }
      if (i->get() < 0 || i->get() > max) {
        fail(n, path, fmt::format("{} is out of 0..{} (a {})", i->get(), max, law::field_type_name(e.type)));
        return;
      }
      v = static_cast<double>(i->get());
    }
    values[e.index] = v;
  }

  void walk(const toml::node& n, const std::string& path) {
    if (!error.empty()) return;
    if (const toml::table* t = n.as_table()) {
      if (expected.count(path) != 0u) {
        fail(n, path, "expected a number, not a table");
        return;
      }
      for (auto&& [k, v] : *t) walk(v, path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()));
      return;
    }
    if (const toml::array* a = n.as_array()) {
      if (expected.count(path) != 0u) {
        fail(n, path, "expected a number, not a list");
        return;
      }
      if (!is_container(path)) {
        unknown(n, path);
        return;
      }
      for (std::size_t i = 0; i < a->size(); ++i) walk((*a)[i], fmt::format("{}[{}]", path, i));
      return;
    }
    leaf(n, path);
  }
};

// The line of `key` in the document, or of the nearest table above it that is there.
std::uint32_t line_of(const toml::table& doc, std::string key) {
  while (!key.empty()) {
    if (const toml::node* n = doc.at_path(key).node()) return n->source().begin.line;
    const std::size_t cut = key.find_last_of(".[");
    if (cut == std::string::npos) break;
    key.erase(cut);
  }
  return 0;
}

// [gains]: the law's gains by name (the parameter table's law gains; a per-joint one as one number
// or a list of 4), each in its range; an unknown key is refused with the names known.
std::string read_gains(const toml::table& t, const std::string& file, std::vector<Assignment>& out) {
  std::string names;
  for (const ParamEntry& p : param_table()) {
    if (!p.law_gain || p.joint > 0) continue;
    names += (names.empty() ? "" : ", ") + p.name.substr(0, p.name.find('['));
  }
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    const std::string full = "gains." + key;
    const auto line = k.source().begin.line ? k.source().begin.line : v.source().begin.line;
    const auto at = [&](const toml::node& n) { return fmt::format("{}:{}: key '{}': ", file, n.source().begin.line, full); };
    const ParamEntry* scalar = find_param(key);
    const ParamEntry* first = find_param(key + "[1]");
    if ((scalar == nullptr || !scalar->law_gain) && (first == nullptr || !first->law_gain))
      return fmt::format("{}:{}: unknown key '{}' (known: {})", file, line, full, names);
    std::vector<std::pair<const ParamEntry*, const toml::node*>> values;
    if (scalar != nullptr) {
      values.emplace_back(scalar, &v);
    } else if (v.is_number()) {
      for (int j = 1; j <= kJoints; ++j) values.emplace_back(find_param(fmt::format("{}[{}]", key, j)), &v);
    } else if (const toml::array* a = v.as_array(); a != nullptr && a->size() == static_cast<std::size_t>(kJoints)) {
      for (int j = 1; j <= kJoints; ++j)
        values.emplace_back(find_param(fmt::format("{}[{}]", key, j)), &(*a)[static_cast<std::size_t>(j - 1)]);
    } else {
      return at(v) + fmt::format("expected a number (all joints) or a list of {} numbers (joints 1-{})", kJoints, kJoints);
    }
    for (const auto& [p, n] : values) {
      double x = 0.0;
      if (const auto* i = n->as_integer()) {
        x = static_cast<double>(i->get());
      } else if (const auto* f = n->as_floating_point()) {
        x = f->get();
      } else {
        return at(*n) + fmt::format("{}: expected a number", p->name);
      }
      if (!std::isfinite(x) || x < static_cast<double>(p->min) || x > static_cast<double>(p->max))
        return at(*n) + fmt::format("{}: {} is out of range [{}, {}]", p->name, x, p->min, p->max);
      out.push_back({p, static_cast<float>(x)});
    }
  }
  return {};
}

ConfigFileResult parse_doc(const toml::table& doc, const std::string& name) {
  Reader r(name);
  // The top level: [gains] read here, the other tools' tables left to them, the rest the
  // configuration's.
  std::vector<Assignment> gains;
  for (auto&& [k, v] : doc) {
    const std::string key(k.str());
    if (other_tools_table(key)) continue;
    if (key == "gains") {
      const toml::table* t = v.as_table();
      if (t == nullptr) return {std::nullopt, fmt::format("{}:{}: key 'gains': expected a table [gains]", name, v.source().begin.line), false, {}};
      if (std::string e = read_gains(*t, name, gains); !e.empty()) return {std::nullopt, e, false, {}};
      continue;
    }
    r.walk(v, key);
    if (!r.error.empty()) return {std::nullopt, r.error, false, {}};
  }
  bool any_config = false;
  for (const auto& [key, e] : r.expected) any_config = any_config || e.seen;
  if (!any_config && !gains.empty()) return {std::nullopt, {}, false, gains};
  if (!any_config)
    return {std::nullopt,
            fmt::format("{}: nothing to load: neither the board's configuration (`comanip-can config-template` "
                        "writes it) nor [gains]",
                        name),
            false, {}};
  std::vector<std::string> missing;
  for (const auto& [key, e] : r.expected)
    if (!e.seen) missing.push_back(key);
  if (!missing.empty()) {
    // The first missing in the walk's order, for a message that follows the template.
    std::size_t first = 0;
    for (std::size_t k = 1; k < missing.size(); ++k)
      if (r.expected[missing[k]].index < r.expected[missing[first]].index) first = k;
    return {std::nullopt,
            fmt::format("{}: missing key '{}'{}: every field is required (`comanip-can config-template` writes "
                        "them all)",
                        name, missing[first],
                        missing.size() > 1 ? fmt::format(" and {} more", missing.size() - 1) : std::string()),
            false, {}};
  }
  law::RcmParams p = law::reference_rcm_params();
  std::size_t k = 0;
  law::for_each_config_field(p.config, [&](const law::ConfigField& f, auto& v) {
    if (f.role != law::FieldRole::kLoaded) return;
    v = static_cast<std::remove_cvref_t<decltype(v)>>(r.values[k++]);
  });
  if (const law::ParamError e = law::validate(p)) {
    // The error names the field as the walk and this file do ("motors[1].resistance_ohm").
    char key[96];
    law::format_error_name(e, key);
    return {std::nullopt, fmt::format("{}:{}: key '{}': {}", name, line_of(doc, key), key, law::describe(e.code)),
            false, {}};
  }
  return {p.config, {}, false, gains};
}

std::string number_text(float v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// What a reader needs beside the unit; by dotted key without indices.
const std::map<std::string, std::string>& notes() {
  static const std::map<std::string, std::string> n{
      {"control_rate_Hz", "the control step's rate"},
      {"tick_rate_Hz", "rate of the sample tick: a whole multiple of control_rate_Hz"},
      {"velocity_cutoff_Hz", "the joint-velocity estimate's low-pass, at most control_rate_Hz / 4"},
      {"bus_volts_per_count", "bus-voltage ADC scale (ADC3 behind its divider)"},
      {"bus_undervoltage_V", "below this no duty is computed"},
      {"duty_limit", "0 < d <= 1 (bootstrap headroom)"},
      {"arm.pitch_tilt_rad", "theta0, the instrument's tilt at q = 0, in (0, pi/2)"},
      {"arm.handle_to_tip_m", "|O2O1|: the handle (sensor 2's point O2) above the tip O1"},
      {"arm.sensor1_in_instrument", "rotation of sensor 1's frame in the instrument frame"},
      {"arm.sensor2_in_instrument", "rotation of sensor 2's frame in the instrument frame"},
      {"arm.joint_min", "joint ranges (yaw, pitch, roll, insertion), excluding the singularities"},
      {"sensor1.calibration", "gauge volts (bias removed) -> [f; m] at O1 in F1, row by row"},
      {"sensor2.calibration", "gauge volts (bias removed) -> [f; m] at O2 in F2, row by row"},
      {"sensor1.carried_com_m", "in F1, from O1"},
      {"sensor2.carried_com_m", "in F2, from O2"},
      {"motors.gear_ratio", "motor rad per joint unit, signed"},
      {"motors.rotor_inertia_kgm2", "adds N^2 times itself to M(q)"},
      {"motors.amps_per_count", "current sense: amps = (counts - zero) * amps_per_count"},
      {"encoders.counter_bits", "2..32 (TIM3/TIM4 16, TIM2/TIM5 32)"},
      {"encoders.position_per_count", "signed"},
  };
  return n;
}

const char* section_note(const std::string& group) {
  if (group == "arm") return "the arm model: geometry, inertias, workspace";
  if (group == "sensor1") return "force/torque sensor 1: organ side, point O1";
  if (group == "sensor2") return "force/torque sensor 2: the surgeon's handle, point O2";
  return "";
}

}  // namespace

bool other_tools_table(const std::string& key) {
  // The simulator's scenario tables and the rates comanip-passivity and the simulator take
  // ([controller]: the board's own rates are this file's control_rate_Hz, velocity_cutoff_Hz).
  for (const char* k : {"controller", "scenario", "plant", "organ", "surgeon", "beta_schedule"})
    if (key == k) return true;
  return false;
}

ConfigFileResult parse_config_toml(const std::string& text, const std::string& name) {
  toml::table doc;
  try {
    doc = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    return {std::nullopt,
            fmt::format("{}:{}: not valid TOML (column {}): {}", name, e.source().begin.line, e.source().begin.column,
                        e.description()),
            false, {}};
  }
  return parse_doc(doc, name);
}

ConfigFileResult read_config_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {std::nullopt, fmt::format("cannot read {}", path), true, {}};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return {std::nullopt, fmt::format("reading {} failed", path), true, {}};
  return parse_config_toml(text.str(), path);
}

std::string config_template(const law::RcmConfig& c) {
  struct Entry {
    std::string name;
    std::vector<std::string> values;
    std::vector<std::string> units;
    int rows = 0, cols = 0;  // 0: scalar; rows only: a list; both: a matrix
  };
  struct Section {
    std::string group;
    int index = -1;
    std::vector<Entry> entries;
  };
  std::vector<Section> sections{{"", -1, {}}};
  law::for_each_config_field(c, [&](const law::ConfigField& f, const auto& v) {
    if (f.role != law::FieldRole::kLoaded) return;
    Section* s = nullptr;
    for (Section& x : sections)
      if (x.group == f.group && x.index == f.group_index) s = &x;
    if (s == nullptr) s = &sections.emplace_back(Section{f.group, f.group_index, {}});
    if (s->entries.empty() || s->entries.back().name != f.name) s->entries.push_back(Entry{f.name, {}, {}, 0, 0});
    Entry& e = s->entries.back();
    using T = std::remove_cvref_t<decltype(v)>;
    if constexpr (std::is_same_v<T, float>) {
      e.values.push_back(number_text(v));
    } else {
      e.values.push_back(fmt::format("{}", static_cast<unsigned>(v)));
    }
    e.units.emplace_back(f.unit);
    if (f.i >= 0) e.rows = std::max(e.rows, f.i + 1);
    if (f.j >= 0) e.cols = std::max(e.cols, f.j + 1);
  });

  std::string out;
  out += "# The board's configuration: the law's LawConfig (docs/can-protocol.md, \"Configuration load\").\n";
  out += "# Written by `comanip-can config-template`; load it with `comanip-can load-config FILE.toml`.\n";
  out += "# Every field is required. Units after '#' (N.m/V: newton-metres per volt; kg.m2: kg m^2).\n";
  out += "# Not here: the sensors' biases (sensorN.bias_V), which the board's tare sets: after a new\n";
  out += "# calibration or carried weight, tare again (`comanip-can tare`).\n";
  for (const Section& s : sections) {
    out += "\n";
    if (!s.group.empty()) {
      if (s.index >= 0) {
        // The key path counts from 0 (the firmware's field names, which the board's field-list CRC
        // covers); the comment says which joint, counted from 1 as everywhere else.
        static constexpr const char* kJointNames[] = {"yaw", "pitch", "roll", "insertion"};
        out += fmt::format("[[{}]]  # {}[{}]: joint {}, {}\n", s.group, s.group, s.index, s.index + 1,
                           s.index < 4 ? kJointNames[s.index] : "");
      } else {
        const std::string note = section_note(s.group);
        out += fmt::format("[{}]{}\n", s.group, note.empty() ? "" : "  # " + note);
      }
    }
    for (const Entry& e : s.entries) {
      const std::string key = s.group.empty() ? e.name : s.group + "." + e.name;
      std::string unit = e.units.front();
      bool same = true;
      for (const std::string& u : e.units) same = same && u == unit;
      if (!same && e.cols == 0) {
        unit.clear();
        for (std::size_t i = 0; i < e.units.size(); ++i) unit += (i ? ", " : "") + e.units[i];
      } else if (!same) {
        unit = "rows:";
        for (int r = 0; r < e.rows; ++r) unit += " " + e.units[static_cast<std::size_t>(r * e.cols)];
      }
      const auto note = notes().find(key);
      const std::string comment =
          "  # " + unit + (note != notes().end() ? "; " + note->second : std::string());
      if (e.rows == 0) {
        out += fmt::format("{} = {}{}\n", e.name, e.values.front(), comment);
      } else if (e.cols == 0) {
        out += fmt::format("{} = [{}]{}\n", e.name, fmt::join(e.values, ", "), comment);
      } else {
        out += fmt::format("{} = [{}\n", e.name, comment);
        for (int r = 0; r < e.rows; ++r) {
          const auto from = e.values.begin() + r * e.cols;
          out += fmt::format("  [{}],\n", fmt::join(from, from + e.cols, ", "));
        }
        out += "]\n";
      }
    }
    if (s.group == "sensor1" || s.group == "sensor2") out += "# bias_V: set by the board's tare, not by this file\n";
  }
  return out;
}

}  // namespace comanip::can_tool
