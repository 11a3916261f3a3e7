#pragma once
// The DBC of the protocol, generated from the messages' descriptors
// (firmware/can/can_message_specs.hpp: start bit, width, kind, scale, unit, value table) and the
// codec's names (reasons, states, the parameter table). check_dbc.py decodes the codec's own frames
// with the committed DBC and compares every signal; tests/unit/can/can_message_specs_test.cpp
// checks the codec against the descriptors bit for bit.
#include <cstdint>
#include <string>
#include <vector>

namespace comanip::can::dbc {

struct Signal {
  std::string name;
  unsigned start = 0;  // bit of the LSB, Intel (little-endian) numbering: byte · 8 + bit
  unsigned bits = 8;
  bool is_signed = false;
  bool is_float = false;  // IEEE binary32 (SIG_VALTYPE_ 1)
  double factor = 1.0;
  double min = 0.0, max = 0.0;
  std::string unit;
  std::string value_table;  // name of a VAL_TABLE_, or empty
  std::string comment;
  // A one-bit signal that names bit `bit` of the word signal `word` of the same message (the
  // heartbeat's flags and faults, telemetry's law_status): a DBC reader sees each bit by name.
  std::string word;
  unsigned bit = 0;
};

struct Message {
  std::string name;
  std::uint8_t type = 0;
  std::uint8_t len = 0;
  bool from_board = true;      // else from the host
  bool broadcast = false;      // also sent to node 0 (one more DBC message, "<name>_Broadcast")
  std::string comment;
  std::vector<Signal> signals;
};

struct ValueTable {
  std::string name;
  std::vector<std::pair<int, std::string>> values;
};

inline constexpr int kJoints = 4;  // the RCM arm's (law::RcmLaw::n, checked in dbc_spec.cpp)

// Every message.
std::vector<Message> messages();
// The value tables the signals name.
std::vector<ValueTable> value_tables();
// The DBC text for the board at `node` (its broadcast messages at node 0).
std::string dbc_text(std::uint8_t node);
// The parameter table as the Markdown block of docs/can-protocol.md.
std::string params_markdown();
// The messages' layouts (firmware/can/can_message_specs.hpp) as the Markdown block of
// docs/can-protocol.md.
std::string layouts_markdown();

}  // namespace comanip::can::dbc
