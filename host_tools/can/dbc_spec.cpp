#include "host_tools/can/dbc_spec.hpp"

#include <cstdio>
#include <string>

#include "firmware/can/can_messages.hpp"
#include "firmware/can/can_params.hpp"
#include "firmware/can/can_telemetry.hpp"
#include "firmware/law/rcm_law.hpp"

namespace comanip::can::dbc {

static_assert(kJoints == law::RcmLaw::n, "the DBC describes the board's arm");

namespace {

// A number as the DBC writes it: fixed point, no exponent, no trailing zeros.
std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9f", v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}
// A parameter's bound (a float): its shortest decimal form, 7 significant digits.
std::string num_f(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", static_cast<double>(v));
  return buf;
}

Signal u(std::string name, unsigned byte, unsigned bits, std::string table = "", std::string comment = "") {
  Signal s;
  s.name = std::move(name);
  s.start = byte * 8;
  s.bits = bits;
  s.max = static_cast<double>((1ull << bits) - 1);
  s.value_table = std::move(table);
  s.comment = std::move(comment);
  return s;
}
// Unsigned with a scale: counts per unit from the codec.
Signal scaled_u(std::string name, unsigned byte, unsigned bits, float counts, std::string unit, std::string comment) {
  Signal s = u(std::move(name), byte, bits, "", std::move(comment));
  s.factor = 1.0 / static_cast<double>(counts);
  s.max = static_cast<double>((1ull << bits) - 1) * s.factor;
  s.unit = std::move(unit);
  return s;
}
// Signed with a scale; the range excludes the NaN code −2^(bits−1).
Signal scaled_i(std::string name, unsigned byte, unsigned bits, float counts, std::string unit, std::string comment) {
  Signal s = scaled_u(std::move(name), byte, bits, counts, std::move(unit), std::move(comment));
  s.is_signed = true;
  s.max = static_cast<double>((1ll << (bits - 1)) - 1) * s.factor;
  s.min = -s.max;
  return s;
}
// [0|0]: no range (any binary32).
Signal f32(std::string name, unsigned byte, std::string unit, std::string comment, double lo = 0.0, double hi = 0.0) {
  Signal s;
  s.name = std::move(name);
  s.start = byte * 8;
  s.bits = 32;
  s.is_float = true;
  s.min = lo;
  s.max = hi;
  s.unit = std::move(unit);
  s.comment = std::move(comment);
  return s;
}

Message msg(std::string name, MsgType t, std::uint8_t len, bool from_board, std::string comment,
            std::vector<Signal> signals, bool broadcast = false) {
  return {std::move(name), static_cast<std::uint8_t>(t), len, from_board, broadcast, std::move(comment), std::move(signals)};
}

}  // namespace

std::vector<Message> messages() {
  constexpr bool kBoard = true, kHost = false;
  std::vector<Message> m;
  m.push_back(msg("Command", MsgType::kCommand, Command::kLen, kHost,
                  "arm, disarm, tare, clear fault, save (refused while armed); node 0: every board",
                  {u("code", 0, 8, "CommandCode"), u("token", 1, 8, "", "echoed in CommandReply")}, true));
  m.push_back(msg("CommandReply", MsgType::kCommandReply, CommandReply::kLen, kBoard, "the outcome of a Command or a RampBeta",
                  {u("code", 0, 8, "CommandCode"), u("token", 1, 8), u("result", 2, 8, "Reason"),
                   u("state", 3, 8, "BoardState", "the board's state after the command")}));
  m.push_back(msg("RampBeta", MsgType::kRampBeta, RampBeta::kLen, kHost, "beta to target over duration (0: a step)",
                  {f32("target", 0, "1", "the new beta", std::stod(num_f(law::kBetaSpec.min)), std::stod(num_f(law::kBetaSpec.max))),
                   scaled_u("duration", 4, 16, 1000.0f, "s", "ramp time, 1 ms a count"), u("token", 6, 8)}));
  m.push_back(msg("Heartbeat", MsgType::kHeartbeat, Heartbeat::kLen, kBoard, "every 100 ms from boot",
                  {u("state", 0, 8, "BoardState"), u("flags", 1, 8, "", "bit 0 host present, 1 staging open, 2 transfer open, 3 unsaved, 4 telemetry on, 5 beta ramping, 6 configured"),
                   u("faults", 2, 16, "", "latched fault word, app::FaultBit bits 0..15"),
                   scaled_u("uptime", 4, 32, 1000.0f, "s", "time since boot, 1 ms a count")}));
  m.push_back(msg("HostHeartbeat", MsgType::kHostHeartbeat, HostHeartbeat::kLen, kHost,
                  "every 100 ms while a host is connected; node 0: every board",
                  {u("counter", 0, 8)}, true));
  m.push_back(msg("ParamRead", MsgType::kParamRead, ParamRead::kLen, kHost, "read one parameter",
                  {u("index", 0, 8, "ParamIndex"), u("source", 1, 8, "ParamSource")}));
  m.push_back(msg("ParamWrite", MsgType::kParamWrite, ParamWrite::kLen, kHost,
                  "write one parameter, at once (validated with the whole set) or into the staged set",
                  {u("index", 0, 8, "ParamIndex"), u("mode", 1, 8, "WriteMode"), f32("value", 2, "", "in the parameter's unit")}));
  m.push_back(msg("ParamReply", MsgType::kParamReply, ParamReply::kLen, kBoard,
                  "ack (result ok) or nack of a read or a write, with the value after it",
                  {u("index", 0, 8, "ParamIndex"), u("op", 1, 8, "ParamOp"), u("result", 2, 8, "Reason"),
                   f32("value", 4, "", "in force (or staged) after the operation")}));
  m.push_back(msg("Stage", MsgType::kStage, Stage::kLen, kHost, "begin, commit or abort a staged gain set",
                  {u("op", 0, 8, "StageOp"), u("writes", 1, 8, "", "commit: staged writes the host sent")}));
  m.push_back(msg("StageReply", MsgType::kStageReply, StageReply::kLen, kBoard, "the outcome of a Stage",
                  {u("op", 0, 8, "StageOp"), u("result", 1, 8, "Reason"),
                   u("bad_index", 2, 8, "ParamIndex", "the parameter a refused commit names (255: none)"),
                   u("writes", 3, 8, "", "staged writes the board accepted")}));
  m.push_back(msg("ConfigControl", MsgType::kConfigControl, ConfigControl::kLen, kHost,
                  "begin, commit or abort a configuration transfer",
                  {u("op", 0, 8, "ConfigOp"), u("section", 1, 8), u("length", 2, 16, "", "bytes"),
                   u("crc", 4, 32, "", "CRC-32 of the blob")}));
  {
    std::vector<Signal> s{u("chunk", 0, 16, "", "bytes chunk*6 .. chunk*6+5")};
    for (unsigned i = 0; i < kConfigChunkBytes; ++i) s.push_back(u("byte" + std::to_string(i), 2 + i, 8));
    m.push_back(msg("ConfigData", MsgType::kConfigData, ConfigData::kLen, kHost, "one chunk of the configuration blob", s));
  }
  m.push_back(msg("ConfigReply", MsgType::kConfigReply, ConfigReply::kLen, kBoard, "the outcome of a ConfigControl or a ConfigData",
                  {u("op", 0, 8, "ConfigOp"), u("result", 1, 8, "Reason"), u("next_chunk", 2, 16),
                   u("crc", 4, 32, "", "commit: CRC-32 of what the board received")}));
  m.push_back(msg("VersionRequest", MsgType::kVersionRequest, VersionRequest::kLen, kHost,
                  "the board answers Version and BoardInfo; node 0: every board", {}, true));
  m.push_back(msg("Version", MsgType::kVersion, Version::kLen, kBoard, "protocol and firmware version, build id",
                  {u("protocol", 0, 8), u("major", 1, 8), u("minor", 2, 8), u("patch", 3, 8),
                   u("build_id", 4, 32, "", "first 8 hex digits of the git commit")}));
  m.push_back(msg("BoardInfo", MsgType::kBoardInfo, BoardInfo::kLen, kBoard, "joints, parameter table and configuration size",
                  {u("joints", 0, 8), u("param_count", 1, 8), u("config_length", 2, 16, "", "bytes"),
                   u("param_table_crc", 4, 32, "", "CRC-32 of the parameter table")}));
  m.push_back(msg("TelemetryStatus", MsgType::kTelemetryStatus, TelemetryStatus::kLen, kBoard,
                  "first frame of a telemetry sample",
                  {u("seq", 0, 8, "", "sample sequence number, shared by the sample's frames"),
                   u("law_status", 1, 16, "", "law::StatusBit word"),
                   scaled_u("beta", 3, 16, kBetaCounts, "1", "beta in force"),
                   scaled_u("step_time", 5, 16, kStepTimeCounts, "us", "longest control step since the previous sample"),
                   u("overruns", 7, 8, "", "overrun steps since the previous sample, saturating")}));
  // The RCM arm's joints (arm/rcm_arm.hpp): three rotations about axes through the fulcrum, then the
  // insertion along the instrument.
  constexpr bool kPrismatic[kJoints] = {false, false, false, true};
  for (int j = 0; j < kJoints; ++j) {
    const std::string js = std::to_string(j);
    const bool lin = kPrismatic[j];
    const std::string force = lin ? "N" : "N.m", pos = lin ? "m" : "rad", vel = lin ? "m/s" : "rad/s";
    m.push_back({"TelemetryTorques" + js, telemetry_torques_type(j), kTelemetryJointLen, kBoard, false,
                 "joint " + js + ": surgeon, organ and desired generalised forces, duty",
                 {u("seq", 0, 8), scaled_i("tau_s", 1, 16, kTorqueCounts, force, "surgeon's torque"),
                  scaled_i("tau_e", 3, 16, kTorqueCounts, force, "instrument on organ"),
                  scaled_i("tau_d", 5, 16, kTorqueCounts, force, "beta G tau_s after the ceiling"),
                  scaled_i("duty", 7, 8, kDutyCounts, "1", "PWM duty")}});
    m.push_back({"TelemetryMotion" + js, telemetry_motion_type(j), kTelemetryJointLen, kBoard, false,
                 "joint " + js + ": force error, position and velocity",
                 {u("seq", 0, 8), scaled_i("eps", 1, 16, kTorqueCounts, force, "tau_d - tau_e"),
                  scaled_i("q", 3, 24, kPositionCounts, pos, "position"),
                  scaled_i("qd", 6, 16, kVelocityCounts, vel, "velocity")}});
  }
  return m;
}

std::vector<ValueTable> value_tables() {
  std::vector<ValueTable> t;
  ValueTable reason{"Reason", {}};
  for (const ReasonInfo& r : kReasonTable) reason.values.emplace_back(static_cast<int>(r.reason), r.name);
  t.push_back(reason);
  ValueTable state{"BoardState", {}};
  for (std::size_t i = 0; i < kBoardStateNames.size(); ++i) state.values.emplace_back(static_cast<int>(i), kBoardStateNames[i]);
  t.push_back(state);
  ValueTable code{"CommandCode", {}};
  for (std::size_t i = 1; i < kCommandNames.size(); ++i) code.values.emplace_back(static_cast<int>(i), kCommandNames[i]);
  t.push_back(code);
  ValueTable index{"ParamIndex", {}};
  for (int i = 0; i < param_count<kJoints>(); ++i) {
    char name[48];
    param_display_name(param_info<kJoints>(i), name, sizeof name);
    index.values.emplace_back(i, name);
  }
  index.values.emplace_back(kNoIndex, "none");
  t.push_back(index);
  t.push_back({"ParamSource", {{0, "in_force"}, {1, "staged"}}});
  t.push_back({"WriteMode", {{0, "immediate"}, {1, "staged"}}});
  t.push_back({"ParamOp", {{0, "read_in_force"}, {1, "read_staged"}, {2, "write_immediate"}, {3, "write_staged"}}});
  t.push_back({"StageOp", {{1, "begin"}, {2, "commit"}, {3, "abort"}}});
  t.push_back({"ConfigOp", {{1, "begin"}, {2, "commit"}, {3, "abort"}, {4, "data"}}});
  return t;
}

std::string dbc_text(std::uint8_t node) {
  const auto msgs = messages();
  const auto tables = value_tables();
  std::string o;
  o += "VERSION \"comanip CAN protocol " + std::to_string(kProtocolVersion) + "\"\n\n\n";
  o += "NS_ :\n\tCM_\n\tVAL_\n\tVAL_TABLE_\n\tSIG_VALTYPE_\n\n";
  o += "BS_:\n\n";
  o += "BU_: Board Host\n\n";
  for (const ValueTable& t : tables) {
    o += "VAL_TABLE_ " + t.name;
    for (const auto& [v, name] : t.values) o += " " + std::to_string(v) + " \"" + name + "\"";
    o += " ;\n";
  }
  o += "\n";
  struct Placed {
    const Message* m;
    std::string name;
    std::uint16_t id;
  };
  std::vector<Placed> placed;
  for (const Message& m : msgs) {
    if (m.broadcast) placed.push_back({&m, m.name + "_Broadcast", make_id(kBroadcastNode, m.type)});
  }
  for (const Message& m : msgs) placed.push_back({&m, m.name, make_id(node, m.type)});
  for (const Placed& p : placed) {
    const Message& m = *p.m;
    const char* sender = m.from_board ? "Board" : "Host";
    const char* receiver = m.from_board ? "Host" : "Board";
    o += "BO_ " + std::to_string(p.id) + " " + p.name + ": " + std::to_string(m.len) + " " + sender + "\n";
    for (const Signal& s : m.signals) {
      o += " SG_ " + s.name + " : " + std::to_string(s.start) + "|" + std::to_string(s.bits) + "@1" +
           (s.is_signed || s.is_float ? "-" : "+") + " (" + num(s.factor) + ",0) [" + num(s.min) + "|" + num(s.max) +
           "] \"" + s.unit + "\" " + receiver + "\n";
    }
    o += "\n";
  }
  o += "CM_ \"comanip CAN protocol (docs/can-protocol.md), generated by comanip-can-dbc from firmware/can; board node " +
       std::to_string(node) + ", identifier = node * 64 + type; do not edit\";\n";
  for (const Placed& p : placed) {
    o += "CM_ BO_ " + std::to_string(p.id) + " \"" + p.m->comment + "\";\n";
    for (const Signal& s : p.m->signals) {
      if (!s.comment.empty()) o += "CM_ SG_ " + std::to_string(p.id) + " " + s.name + " \"" + s.comment + "\";\n";
    }
  }
  o += "\n";
  for (const Placed& p : placed) {
    for (const Signal& s : p.m->signals) {
      if (s.value_table.empty()) continue;
      for (const ValueTable& t : tables) {
        if (t.name != s.value_table) continue;
        o += "VAL_ " + std::to_string(p.id) + " " + s.name;
        for (const auto& [v, name] : t.values) o += " " + std::to_string(v) + " \"" + name + "\"";
        o += " ;\n";
      }
    }
  }
  o += "\n";
  for (const Placed& p : placed) {
    for (const Signal& s : p.m->signals) {
      if (s.is_float) o += "SIG_VALTYPE_ " + std::to_string(p.id) + " " + s.name + " : 1;\n";
    }
  }
  return o;
}

std::string params_markdown() {
  std::string o = "| index | name | unit | min | max | group |\n| --- | --- | --- | --- | --- | --- |\n";
  for (int i = 0; i < param_count<kJoints>(); ++i) {
    const ParamInfo p = param_info<kJoints>(i);
    char name[48];
    param_display_name(p, name, sizeof name);
    std::string unit;
    for (const char* c = p.spec->unit; *c != '\0'; ++c) {
      if (*c == '|') unit += '\\';  // a table cell
      unit += *c;
    }
    o += "| " + std::to_string(i) + " | `" + name + "` | " + unit + " | " + num_f(p.spec->min) + " | " +
         num_f(p.spec->max) + " | " + (p.law_gain ? "law gain" : "link") + " |\n";
  }
  return o;
}

}  // namespace comanip::can::dbc
