#include "host_tools/can/tool/commands.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>

#include "firmware/can/can_params.hpp"
#include "firmware/can/config_blob.hpp"
#include "firmware/law/rcm_law.hpp"
#include "host_tools/can/tool/candump_log.hpp"
#include "host_tools/can/tool/config_file.hpp"
#include "host_tools/can/tool/config_transfer.hpp"
#include "host_tools/can/tool/duration.hpp"
#include "host_tools/can/tool/frame_text.hpp"
#include "host_tools/can/tool/monitor_view.hpp"
#include "host_tools/can/tool/plot.hpp"
#include "host_tools/can/tool/telemetry_csv.hpp"

namespace comanip::can_tool {

namespace {

int report(const Status& s, CommandIo io) {
  if (!s.ok()) io.err << "comanip-can: " << s.message << "\n";
  return to_int(s.code);
}
int usage(const std::string& message, CommandIo io) { return report(Status::fail(ExitCode::kUsage, message), io); }

const char* state_name(can::BoardState s) { return can::kBoardStateNames[static_cast<std::size_t>(s)]; }

// Sets telemetry_rate for a monitor or record run and puts the old value back afterwards (a
// forgotten 400 Hz stream would keep half the bus busy).
class RateScope {
 public:
  RateScope(BoardClient& c, float rate) : client_(c), rate_(rate) {}
  // `if_off` > 0: the rate to set when none was asked for and telemetry is off on the board.
  Status begin(float& in_force, float if_off = 0.0f) {
    const ParamEntry& p = *find_param("telemetry_rate");
    if (Status s = client_.read_param(p, previous_); !s.ok()) return s;
    in_force = previous_;
    if (rate_ <= 0.0f && previous_ <= 0.0f) rate_ = if_off;
    if (rate_ <= 0.0f || rate_ == previous_) return Status::success();
    if (Status s = client_.write_param(p, rate_, in_force); !s.ok()) return s;
    changed_ = true;
    return Status::success();
  }
  bool changed() const { return changed_; }
  // Returns a message if the old rate could not be put back.
  std::string end() {
    if (!changed_) return {};
    float in_force = 0.0f;
    const Status s = client_.write_param(*find_param("telemetry_rate"), previous_, in_force);
    changed_ = false;
    return s.ok() ? std::string() : "could not put telemetry_rate back: " + s.message;
  }

 private:
  BoardClient& client_;
  float rate_;
  float previous_ = 0.0f;
  bool changed_ = false;
};

std::optional<double> duration_arg(const std::string& text, const char* option, CommandIo io, int& rc) {
  const DurationParse d = parse_duration(text);
  if (!d.seconds) {
    rc = usage(fmt::format("{}: {}", option, d.error), io);
    return std::nullopt;
  }
  return d.seconds;
}

}  // namespace

int run_status(const Connect& connect, CommandIo io) {
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  // A heartbeat every 100 ms: the 350 ms of the presence rule is enough for a fresh one.
  if (Status s = c->wait_heartbeat(kLostAfter_s); !s.ok()) return report(s, io);
  const can::Heartbeat& hb = *c->presence().last();
  const BoardIdentity& id = *c->identity();
  io.out << fmt::format("{}\n", c->where());
  io.out << fmt::format("  state     {}\n", state_name(hb.state));
  io.out << fmt::format("  faults    {}\n", fault_names(hb.faults));
  io.out << fmt::format("  flags     {}\n", flag_names(hb.flags));
  io.out << fmt::format("  uptime    {:.2f} s\n", hb.uptime_10ms / 100.0);
  io.out << fmt::format("  firmware  {}.{}.{}, build {:08x}, protocol {}\n", id.version.major, id.version.minor,
                        id.version.patch, id.version.build_id, id.version.protocol);
  io.out << fmt::format("  board     {} joints, {} parameters (table CRC-32 {:08x}, as this tool's), configuration "
                        "blob {} bytes\n",
                        id.info.joints, id.info.param_count, id.info.param_table_crc, id.info.config_length);
  return 0;
}

int run_get(const Connect& connect, const std::vector<std::string>& names, CommandIo io) {
  std::vector<const ParamEntry*> params;
  const bool all = names.size() == 1 && names[0] == "all";
  if (names.empty()) return usage("get: name the parameters (e.g. `get beta kp[1]`) or `get all`", io);
  if (all) {
    for (const ParamEntry& p : param_table()) params.push_back(&p);
  } else {
    for (const std::string& n : names) {
      const ParamEntry* p = find_param(n);
      if (p == nullptr) return usage(unknown_param_message(n), io);
      params.push_back(p);
    }
  }
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  for (const ParamEntry* p : params) {
    float v = 0.0f;
    if (Status s = c->read_param(*p, v); !s.ok()) return report(s, io);
    // β in force is a ramp's target while the ramp runs: the live value beside it.
    std::string live;
    if (p->index == can::kParamBeta) {
      float now = v;
      if (Status s = c->read_param(*p, now, can::ParamSource::kLive); !s.ok()) return report(s, io);
      if (now != v) live = fmt::format("  (now {:.4g}, ramping to it)", now);
    }
    if (all) {
      io.out << fmt::format("{:>3}  {:<20} {:>12} {:<10} [{} .. {}]{}\n", p->index, p->name, format_number(v),
                            p->unit == "1" ? "" : p->unit, format_number(p->min), format_number(p->max), live);
    } else {
      io.out << fmt::format("{} = {}{}\n", p->name, format_value(*p, v), live);
    }
  }
  return 0;
}

int run_set(const Connect& connect, const std::vector<std::string>& assignments, CommandIo io) {
  if (assignments.empty()) {
    return usage("set: give NAME VALUE or NAME=VALUE (e.g. `set beta 0.5`, `set kp[1]=2.5 ki[1]=100`)", io);
  }
  const AssignmentsParse parsed = parse_assignments(assignments);
  if (!parsed.error.empty()) return usage(parsed.error, io);
  std::vector<Assignment> gains, link;
  for (const Assignment& a : parsed.assignments) {
    for (const auto* list : {&gains, &link}) {
      for (const Assignment& o : *list) {
        if (o.param == a.param) return usage(fmt::format("set: {} given twice", o.param->name), io);
      }
    }
    (a.param->law_gain ? gains : link).push_back(a);
  }
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  // Law gains: one alone is an immediate write (the board validates it with the whole set it
  // would make); several go through the staged set, applied whole or not at all.
  if (gains.size() == 1) {
    float in_force = 0.0f;
    if (Status s = c->write_param(*gains[0].param, gains[0].value, in_force); !s.ok()) return report(s, io);
    io.out << fmt::format("{} = {}\n", gains[0].param->name, format_value(*gains[0].param, in_force));
  } else if (gains.size() > 1) {
    if (Status s = c->staged_set(gains); !s.ok()) return report(s, io);
    for (const Assignment& a : gains) io.out << fmt::format("{} = {}\n", a.param->name, format_value(*a.param, a.value));
    io.out << fmt::format("({} gains applied together: staged set committed)\n", gains.size());
  }
  // Link parameters cannot be staged (the protocol refuses it): written one by one, after the gains.
  for (const Assignment& a : link) {
    float in_force = 0.0f;
    if (Status s = c->write_param(*a.param, a.value, in_force); !s.ok()) {
      if (!gains.empty()) s.message += " (the gains above were applied)";
      return report(s, io);
    }
    io.out << fmt::format("{} = {}\n", a.param->name, format_value(*a.param, in_force));
  }
  return 0;
}

int run_command(const Connect& connect, can::CommandCode code, CommandIo io) {
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  can::BoardState after = can::BoardState::kBoot;
  if (Status s = c->command(code, &after); !s.ok()) return report(s, io);
  io.out << fmt::format("{}: {} done, state {}\n", c->where(), can::kCommandNames[static_cast<std::size_t>(code)],
                        state_name(after));
  return 0;
}

int run_ramp(const Connect& connect, const std::string& what, const std::string& value, const std::string& over,
             CommandIo io) {
  if (what != "beta") return usage(fmt::format("ramp: only beta can be ramped (`ramp beta 0.5 --over 2s`), not '{}'", what), io);
  const AssignmentParse a = parse_assignment("beta=" + value);
  if (!a.assignment) return usage("ramp: " + a.error, io);
  int rc = 0;
  const auto seconds = duration_arg(over, "--over", io, rc);
  if (!seconds) return rc;
  const double ms = std::round(*seconds * 1000.0);
  if (ms > 65535.0) return usage(fmt::format("--over {}: a ramp lasts at most 65.535 s (a u16 of ms)", over), io);
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  const auto duration_ms = static_cast<std::uint16_t>(ms);
  if (Status s = c->ramp_beta(a.assignment->value, duration_ms); !s.ok()) return report(s, io);
  if (duration_ms == 0) {
    io.out << fmt::format("{}: beta stepped to {}\n", c->where(), format_number(a.assignment->value));
  } else {
    io.out << fmt::format("{}: beta ramping to {} over {} ms\n", c->where(), format_number(a.assignment->value),
                          duration_ms);
  }
  return 0;
}

int run_monitor(const Connect& connect, const TelemetryOptions& o, CommandIo io) {
  int rc = 0;
  std::optional<double> duration;
  if (!o.duration.empty() && !(duration = duration_arg(o.duration, "--duration", io, rc))) return rc;
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  c->set_stop(o.stop);
  RateScope scope(*c, o.rate_Hz);
  float rate = 0.0f;
  if (Status s = scope.begin(rate, kMonitorRate_Hz); !s.ok()) return report(s, io);
  MonitorState m;
  m.where = c->where();
  m.rate_Hz = rate;
  if (o.rate_Hz <= 0.0f && scope.changed()) {
    // Telemetry was off and no rate was asked for: the monitor turns it on rather than show nothing.
    m.rate_note = "(was off: on for this monitor, off again when it ends)";
    io.err << fmt::format("comanip-can: {}: telemetry was off; telemetry_rate = {} Hz while this monitor runs, "
                          "0 again when it ends (--rate HZ chooses the rate)\n",
                          c->where(), format_number(rate));
  }
  TelemetryAssembler assembler(rate, [&m](const TelemetrySample& s) {
    m.latest = s;
    m.overruns += s.status.overruns;
    m.step_max_us = std::max(m.step_max_us, s.status.step_time_us);
  });
  c->set_telemetry_sink([&assembler](const BoardClient::Frame& f) { assembler.on_frame(f.frame, f.time_s); });
  const double t0 = c->clock().now_s();
  constexpr double kRefresh_s = 0.2;
  if (o.ansi) io.out << monitor_screen_begin();
  Status run;
  for (;;) {
    const double now = c->clock().now_s();
    if ((o.stop && o.stop()) || (duration && now - t0 >= *duration)) break;
    const double slice = duration ? std::min(kRefresh_s, *duration - (now - t0)) : kRefresh_s;
    run = c->pump(std::max(0.0, slice));
    if (!run.ok()) break;
    m.elapsed_s = c->clock().now_s() - t0;
    m.heartbeat = c->presence().last();
    m.board_present = c->presence().present(c->clock().now_s());
    m.complete = assembler.complete();
    m.lost = assembler.lost();
    io.out << render_monitor(m, o.ansi) << std::flush;
  }
  c->set_telemetry_sink(nullptr);
  c->set_stop(nullptr);
  const std::string restore = scope.end();
  // Back on the user's screen: the last view, which the alternate screen took away, then the count.
  if (o.ansi) io.out << monitor_screen_end() << render_monitor(m, false);
  io.out << fmt::format("\n{} samples, {} lost\n", assembler.complete(), assembler.lost());
  if (!restore.empty()) io.err << "comanip-can: " << restore << "\n";
  return report(run, io);
}

std::string recording_meta_path(const std::string& csv) {
  std::string p = csv;
  if (p.size() > 4 && p.substr(p.size() - 4) == ".csv") p.resize(p.size() - 4);
  return p + ".meta.json";
}

int run_record(const Connect& connect, const TelemetryOptions& o, CommandIo io) {
  int rc = 0;
  if (o.duration.empty()) return usage("record: give --duration (e.g. --duration 10s)", io);
  const auto duration = duration_arg(o.duration, "--duration", io, rc);
  if (!duration) return rc;
  // The file first: a run that cannot be saved should not start.
  std::ofstream csv(o.file);
  if (!csv) return report(Status::fail(ExitCode::kIoError, fmt::format("cannot write {}", o.file)), io);
  // Before the first sample, a failure leaves no empty file behind to be taken for a recording.
  const auto fail_early = [&](int code) {
    csv.close();
    std::remove(o.file.c_str());
    return code;
  };
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return fail_early(report(s, io));
  c->set_stop(o.stop);
  RateScope scope(*c, o.rate_Hz);
  float rate = 0.0f;
  if (Status s = scope.begin(rate); !s.ok()) return fail_early(report(s, io));
  if (rate <= 0.0f) {
    return fail_early(
        usage("telemetry is off on the board (telemetry_rate = 0): give --rate HZ (e.g. --rate 200)", io));
  }
  // The metadata (FILE.meta.json): the parameters in force as the recording starts, read before it.
  nlohmann::ordered_json meta;
  const auto wall = std::chrono::system_clock::now();
  {
    const std::time_t t = std::chrono::system_clock::to_time_t(wall);
    std::tm utc{};
    gmtime_r(&t, &utc);
    char iso[32];
    std::strftime(iso, sizeof iso, "%Y-%m-%dT%H:%M:%SZ", &utc);
    meta["start_utc"] = iso;
    meta["start_unix_s"] = std::chrono::duration<double>(wall.time_since_epoch()).count();
  }
  meta["csv"] = o.file;
  meta["tool"] = o.tool_version;
  meta["board"]["where"] = c->where();
  if (const auto& id = c->identity()) {
    meta["board"]["firmware"] = fmt::format("{}.{}.{}", id->version.major, id->version.minor, id->version.patch);
    meta["board"]["build_id"] = fmt::format("{:08x}", id->version.build_id);
    meta["board"]["protocol"] = id->version.protocol;
    meta["board"]["param_table_crc"] = fmt::format("{:08x}", id->info.param_table_crc);
  }
  meta["telemetry_rate_Hz"] = rate;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const ParamEntry& p : param_table()) {
    float v = 0.0f;
    if (Status s = c->read_param(p, v); !s.ok()) return fail_early(report(s, io));
    params[p.name] = {{"value", v}, {"unit", p.unit}};
  }
  meta["parameters_at_start"] = params;
  // β as the samples carry it: its changes (start of a step or a ramp, and where it settles).
  nlohmann::ordered_json beta_changes = nlohmann::ordered_json::array();
  std::optional<float> beta_prev;
  double beta_change_start = 0.0;
  float beta_from = 0.0f;
  bool beta_moving = false;

  csv << telemetry_csv_header();
  std::optional<double> t0;
  TelemetryAssembler assembler(rate, [&](const TelemetrySample& s) {
    if (!t0) t0 = s.time_s;
    HeartbeatColumns hb;
    if (const auto& last = c->presence().last()) {
      hb.state = static_cast<int>(last->state);
      hb.faults = last->faults;
    }
    csv << telemetry_csv_row(s, *t0, hb);
    const double t = s.time_s - *t0;
    const float beta = s.status.beta;
    if (beta_prev) {
      const bool moving = beta != *beta_prev;
      if (moving && !beta_moving) {
        beta_change_start = t;
        beta_from = *beta_prev;
      }
      if (!moving && beta_moving) beta_changes.push_back({{"t_s", beta_change_start}, {"from", beta_from}, {"to", beta}, {"over_s", t - beta_change_start}});
      beta_moving = moving;
    }
    beta_prev = beta;
  });
  c->set_telemetry_sink([&assembler](const BoardClient::Frame& f) { assembler.on_frame(f.frame, f.time_s); });
  const unsigned reboots = c->presence().reboots();
  const double start = c->clock().now_s();
  Status run = c->pump(*duration);
  // The burst in progress at the end may complete (a cut burst is not a loss): 2 periods at most.
  assembler.stop_new_samples();
  const double grace_end = c->clock().now_s() + 2.0 / static_cast<double>(rate) + 0.01;
  while (run.ok() && assembler.pending() && c->clock().now_s() < grace_end) run = c->pump(0.005);
  assembler.finish();
  const double elapsed = c->clock().now_s() - start;
  c->set_telemetry_sink(nullptr);
  c->set_stop(nullptr);
  const std::string restore = scope.end();
  csv.close();
  if (beta_moving) beta_changes.push_back({{"t_s", beta_change_start}, {"from", beta_from}, {"to", nullptr}, {"over_s", nullptr}});
  meta["duration_s"] = elapsed;
  meta["samples"] = assembler.complete();
  meta["lost"] = assembler.lost();
  meta["beta_at_end"] = beta_prev ? nlohmann::ordered_json(*beta_prev) : nlohmann::ordered_json(nullptr);
  meta["beta_changes"] = beta_changes;
  meta["columns"] = "docs/can-tool.md, record: t_s from the first sample; state and faults from the latest heartbeat";
  const std::string meta_path = recording_meta_path(o.file);
  {
    std::ofstream mf(meta_path);
    mf << meta.dump(2) << "\n";
    if (!mf) return report(Status::fail(ExitCode::kIoError, fmt::format("cannot write {}", meta_path)), io);
  }
  io.out << fmt::format("{}: {} samples in {:.3f} s at {} Hz to {} (metadata {}); lost {} ({} never received, {} "
                        "incomplete)\n",
                        c->where(), assembler.complete(), elapsed, rate, o.file, meta_path, assembler.lost(),
                        assembler.gap_lost(), assembler.incomplete());
  if (!restore.empty()) io.err << "comanip-can: " << restore << "\n";
  if (!run.ok()) return report(run, io);
  if (!csv) return report(Status::fail(ExitCode::kIoError, fmt::format("writing {} failed (disk full?)", o.file)), io);
  if (c->presence().reboots() != reboots) {
    return report(Status::fail(ExitCode::kBoardLost, fmt::format("{} rebooted during the recording: the sequence "
                                                                 "restarted, the counts above may be wrong",
                                                                 c->where())),
                  io);
  }
  if (assembler.lost() > 0) {
    return report(Status::fail(ExitCode::kDataLoss,
                               fmt::format("{} telemetry samples lost (the `lost_before` column shows where); a lower "
                                           "--rate or a less loaded bus helps",
                                           assembler.lost())),
                  io);
  }
  return 0;
}

namespace {
// A loaded-field index of the blob → its dotted name.
std::string loaded_field_name(std::uint16_t index) {
  std::string name = "?";
  std::uint16_t k = 0;
  law::RcmConfig c{};
  law::for_each_config_field(c, [&](const law::ConfigField& f, const auto&) {
    if (f.role != law::FieldRole::kLoaded) return;
    if (k++ == index) {
      char text[96];
      law::format_field_name(f, text);
      name = text;
    }
  });
  return name;
}
}  // namespace

namespace {
// The file's [gains] as one staged set: applied whole or not at all, validated by the board with
// its configuration and asked of its passivity gate.
int load_gains(BoardClient& c, const std::string& file, const std::vector<Assignment>& gains, CommandIo io) {
  if (Status s = c.staged_set(gains); !s.ok()) return report(s, io);
  io.out << fmt::format("{}: [gains], {} values applied together (staged set committed)\n", file, gains.size());
  return 0;
}
}  // namespace

int run_load_config(const Connect& connect, const std::string& file, const LoadConfigOptions& options, CommandIo io) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return report(Status::fail(ExitCode::kIoError, fmt::format("cannot read {}", file)), io);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return report(Status::fail(ExitCode::kIoError, fmt::format("reading {} failed", file)), io);
  // A binary blob (it starts with the magic) is checked by decoding it; anything else is TOML.
  std::vector<std::uint8_t> blob(can::kConfigBlobLength);
  const bool binary = bytes.size() >= 4 && std::equal(bytes.begin(), bytes.begin() + 4, can::kConfigBlobMagic);
  std::vector<Assignment> gains;  // the file's [gains]: one staged set after the configuration
  bool has_config = true;
  if (binary) {
    law::RcmConfig c{};
    if (const can::BlobDecode d = can::decode_config_blob(bytes.data(), bytes.size(), c)) {
      std::string what = can::describe(d.error);
      if (d.error == can::BlobError::kWrongLength)
        what += fmt::format(": {} bytes, this tool's blob is {}", bytes.size(), can::kConfigBlobLength);
      if (d.error == can::BlobError::kNotFinite) what += fmt::format(": {}", loaded_field_name(d.field));
      return usage(fmt::format("{}: not a configuration blob for this tool: {}", file, what), io);
    }
    blob = bytes;
  } else {
    const ConfigFileResult r = parse_config_toml(std::string(bytes.begin(), bytes.end()), file);
    if (!r.ok()) return report(Status::fail(r.io_error ? ExitCode::kIoError : ExitCode::kUsage, r.error), io);
    gains = r.gains;
    has_config = r.config.has_value();
    if (has_config) (void)can::encode_config_blob(*r.config, blob.data(), blob.size());
  }
  if (!has_config && !options.blob_out.empty())
    return usage(fmt::format("{}: --blob: the file has no configuration, only [gains]", file), io);
  if (!has_config) {
    if (options.check_only) {
      io.out << fmt::format("{}: [gains] only, {} values in range (the board validates the set again and asks "
                            "the passivity gate)\n",
                            file, gains.size());
      return 0;
    }
    BoardClient* c = nullptr;
    if (Status s = connect(c); !s.ok()) return report(s, io);
    return load_gains(*c, file, gains, io);
  }
  if (!options.blob_out.empty()) {
    std::ofstream out(options.blob_out, std::ios::binary);
    out.write(reinterpret_cast<const char*>(blob.data()), static_cast<std::streamsize>(blob.size()));
    if (!out) return report(Status::fail(ExitCode::kIoError, fmt::format("writing {} failed", options.blob_out)), io);
  }
  if (options.check_only) {
    io.out << fmt::format("{}: {} fields, valid alone (law::validate with the reference gains); blob {} bytes, "
                          "CRC-32 {:08x}. The board validates it again with its gains and the passivity gate.\n",
                          file, can::config_field_count(), blob.size(), can::crc32(blob.data(), blob.size()));
    if (!gains.empty()) io.out << fmt::format("{}: and [gains]: {} values in range\n", file, gains.size());
    return 0;
  }
  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  const std::size_t expected = c->identity()->info.config_length;
  if (expected == 0) {
    // BoardInfo announces no blob: a firmware from before the blob's layout was defined.
    return report(Status::fail(ExitCode::kRefused,
                               fmt::format("{} takes no configuration blob (its BoardInfo announces length 0: the "
                                           "blob's layout is not defined in its firmware yet); nothing sent",
                                           c->where())),
                  io);
  }
  if (blob.size() != expected) {
    return report(Status::fail(ExitCode::kMismatch,
                               fmt::format("{} expects a {}-byte configuration blob (its BoardInfo), this tool's is "
                                           "{}: another configuration layout (firmware and tool from different "
                                           "versions); nothing sent",
                                           c->where(), expected, blob.size())),
                  io);
  }
  TransferReport rep;
  if (Status s = load_config(*c, blob, &rep); !s.ok()) {
    const bool check_finds_it = s.reason == can::Reason::kOutOfRange || s.reason == can::Reason::kInconsistent ||
                                s.reason == can::Reason::kNotFinite;
    if (check_finds_it && !binary) {
      s.message += "; `comanip-can load-config --check FILE` checks a file without a board";
    }
    return report(s, io);
  }
  io.out << fmt::format("{}: configuration of {} bytes loaded ({} chunks, {} sent, {} resends) and in force; the "
                        "tare's biases were kept: tare again (`comanip-can tare`) after a new calibration or "
                        "carried weight. It is not saved to flash (`save` stores gains and link only)\n",
                        c->where(), blob.size(), rep.chunks, rep.sent, rep.rewinds);
  return gains.empty() ? 0 : load_gains(*c, file, gains, io);
}

int run_config_template(const std::string& file, CommandIo io) {
  const std::string text = config_template(law::reference_rcm_params().config);
  if (file.empty() || file == "-") {
    io.out << text;
    return 0;
  }
  std::ofstream out(file);
  out << text;
  if (!out) return report(Status::fail(ExitCode::kIoError, fmt::format("writing {} failed", file)), io);
  return 0;
}

int run_decode(const std::string& file, CommandIo io) {
  std::ifstream f;
  std::istream* in = &std::cin;
  if (file != "-") {
    f.open(file);
    if (!f) return report(Status::fail(ExitCode::kIoError, fmt::format("cannot read {}", file)), io);
    in = &f;
  }
  const DecodeCounts c = decode_candump(*in, file == "-" ? "stdin" : file, io.out, io.err);
  if (c.malformed_lines > 0) {
    return usage(fmt::format("{}: {} line{} not in candump's format (shown above with their numbers)", file,
                             c.malformed_lines, c.malformed_lines > 1 ? "s" : ""),
                 io);
  }
  return 0;
}

int run_plot(const std::string& file, PlotOptions options, CommandIo io) {
  if (options.prefix.empty()) {
    options.prefix = file;
    if (options.prefix.size() > 4 && options.prefix.substr(options.prefix.size() - 4) == ".csv")
      options.prefix.resize(options.prefix.size() - 4);
  }
  PlotFiles files;
  PlotSummary summary;
  if (Status s = plot_record(file, options, &files, &summary); !s.ok()) return report(s, io);
  io.out << fmt::format("{}\n{}\n", files.torques, files.error);
  io.out << fmt::format("joint {}{}; {} event{} marked", summary.joint, options.joint == 0 ? " (the loaded one)" : "",
                        summary.events.size(), summary.events.size() == 1 ? "" : "s");
  for (std::size_t i = 0; i < summary.events.size(); ++i)
    io.out << fmt::format("{} {} at {:.3f} s", i == 0 ? ":" : ",", summary.events[i].what, summary.events[i].t_s);
  io.out << "\n";
  return 0;
}

}  // namespace comanip::can_tool
