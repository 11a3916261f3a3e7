#include "sim_host/scenario/fault_events.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>

#include "firmware/can/can_params.hpp"

namespace comanip::sim {

namespace {

struct KindInfo {
  FaultKind kind;
  const char* name;
  bool has_duration;  // the cause lasts (duration_s applies); false: an event
};

constexpr std::array<KindInfo, kFaultKindCount> kKinds{{
    {FaultKind::kSensorSaturation, "sensor_saturation", true},
    {FaultKind::kCableOff, "cable_off", true},
    {FaultKind::kGaugeStuck, "gauge_stuck", true},
    {FaultKind::kSensorFrozen, "sensor_frozen", true},
    {FaultKind::kEncoderJump, "encoder_jump", false},
    {FaultKind::kJointPush, "joint_push", true},
    {FaultKind::kWindingShort, "winding_short", true},
    {FaultKind::kDriverFault, "driver_fault", true},
    {FaultKind::kHostSilence, "host_silence", true},
    {FaultKind::kEstop, "estop", true},
    {FaultKind::kBusUndervoltage, "bus_undervoltage", true},
    {FaultKind::kMissedInterrupts, "missed_interrupts", false},
    {FaultKind::kOverrun, "overrun", false},
}};

// The largest stall the rig models without a reset: the board's IWDG resets it after 68 ms at the
// fastest LSI (docs/safety.md, "A stalled control interrupt"), which the rig does not model.
constexpr double kWatchdogMin_s = 0.068;

// A 1-based index key ("joint = 2") into 0-based `out`.
void index_key(TomlFields& f, std::string_view key, int& out, int count, bool required) {
  std::uint64_t v = 0;
  f.integer(key, v, 1, static_cast<std::uint64_t>(count));
  if (f.failed()) return;
  if (v == 0) {
    if (required) f.fail(key, fmt::format("missing: which one (1-{})", count));
    return;
  }
  out = static_cast<int>(v) - 1;
}

}  // namespace

const double kModelledHostTimeout_s = static_cast<double>(can::kHostTimeoutSpec.default_value);

const char* fault_kind_name(FaultKind k) {
  for (const KindInfo& i : kKinds)
    if (i.kind == k) return i.name;
  return "";
}

void read_fault_events(const std::string& file, const toml::array& list, double duration_s, double control_rate_Hz,
                       std::vector<FaultEvent>& out, std::optional<ScenarioError>& error) {
  const double period_s = 1.0 / control_rate_Hz;
  for (std::size_t n = 0; n < list.size() && !error; ++n) {
    TomlFields f(file, *list[n].as_table(), fmt::format("faults[{}]", n + 1), error);
    FaultEvent e;
    e.line = f.line();
    e.t_s = -1.0;
    f.number("t_s", e.t_s, 0.0, std::numeric_limits<double>::infinity());
    std::string kind;
    f.choice("kind", kind,
             {"sensor_saturation", "cable_off", "gauge_stuck", "sensor_frozen", "encoder_jump", "joint_push",
              "winding_short", "driver_fault", "host_silence", "estop", "bus_undervoltage", "missed_interrupts",
              "overrun"});
    const KindInfo* info = nullptr;
    for (const KindInfo& i : kKinds)
      if (kind == i.name) info = &i;
    if (f.failed()) return;
    if (info == nullptr) return f.fail("kind", "missing: what goes wrong (sensor_saturation, cable_off, ...)");
    e.kind = info->kind;
    if (e.t_s < 0.0) return f.fail("t_s", "missing: when the fault starts (s)");
    if (e.t_s >= duration_s)
      return f.fail("t_s", fmt::format("{:g} s is not before the end of the run ({:g} s)", e.t_s, duration_s));
    if (info->has_duration) f.number("duration_s", e.duration_s, period_s, 3600.0);
    switch (e.kind) {
      case FaultKind::kSensorSaturation: {
        index_key(f, "sensor", e.sensor, 2, true);
        index_key(f, "gauge", e.gauge, 6, true);
        std::string rail = "high";
        f.choice("rail", rail, {"high", "low"});
        e.rail_high = rail == "high";
        break;
      }
      case FaultKind::kCableOff: {
        index_key(f, "sensor", e.sensor, 2, true);
        std::string pull = "up";
        f.choice("pull", pull, {"up", "down", "mid"});
        e.pull = pull == "up" ? FaultEvent::Pull::kUp : pull == "down" ? FaultEvent::Pull::kDown : FaultEvent::Pull::kMid;
        break;
      }
      case FaultKind::kGaugeStuck:
        index_key(f, "sensor", e.sensor, 2, true);
        index_key(f, "gauge", e.gauge, 6, true);
        break;
      case FaultKind::kSensorFrozen: index_key(f, "sensor", e.sensor, 2, true); break;
      case FaultKind::kEncoderJump: {
        index_key(f, "joint", e.joint, 4, true);
        double counts = 0.0;
        f.number("counts", counts, -1e9, 1e9);
        if (f.failed()) return;
        if (counts == 0.0) return f.fail("counts", "missing or 0: how far the counter jumps (< 0: counts lost)");
        if (counts != std::floor(counts)) return f.fail("counts", fmt::format("{:g} is not a whole number of counts", counts));
        e.counts = static_cast<std::int64_t>(counts);
        break;
      }
      case FaultKind::kJointPush:
        index_key(f, "joint", e.joint, 4, true);
        f.number("load", e.load, -100.0, 100.0);
        if (!f.failed() && e.load == 0.0) return f.fail("load", "missing or 0: the load on the joint (N.m, or N on joint 4)");
        break;
      case FaultKind::kWindingShort:
        index_key(f, "joint", e.joint, 4, true);
        f.number("resistance_ohm", e.resistance_ohm, 1e-3, 100.0);
        if (!f.failed() && e.resistance_ohm == 0.0)
          return f.fail("resistance_ohm", "missing: the winding's resistance once shorted (ohm)");
        break;
      case FaultKind::kDriverFault: index_key(f, "joint", e.joint, 4, true); break;
      case FaultKind::kBusUndervoltage:
        e.bus_V = -1.0;
        f.number("bus_V", e.bus_V, 0.0, 60.0);
        if (!f.failed() && e.bus_V < 0.0) return f.fail("bus_V", "missing: the bus voltage during the sag (V)");
        break;
      case FaultKind::kMissedInterrupts: {
        std::uint64_t count = 0;
        f.integer("count", count, 1, 1'000'000);
        if (f.failed()) return;
        if (count == 0) return f.fail("count", "missing: how many control periods the interrupt misses");
        if (static_cast<double>(count) * period_s >= kWatchdogMin_s)
          return f.fail("count", fmt::format("{} periods ({:g} s) reach the watchdog's 68 ms: the board would reset, "
                                             "which the simulator does not model",
                                             count, static_cast<double>(count) * period_s));
        e.count = static_cast<std::uint32_t>(count);
        break;
      }
      case FaultKind::kHostSilence:
      case FaultKind::kEstop:
      case FaultKind::kOverrun: break;
    }
    f.finish();
    if (f.failed()) return;
    out.push_back(e);
  }
}

}  // namespace comanip::sim
