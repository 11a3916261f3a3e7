#pragma once
// The DBC's description of every message of firmware/can/can_messages.hpp: signal by signal, the
// start bit, width, signedness, scale and unit. The scales and value tables are taken from the
// codec (its count constants, reason and state names, the parameter table), the bit positions are
// written here a second time on purpose: check_dbc.py decodes the codec's own frames with the DBC
// generated from this table and compares every signal, so a layout that differs is caught.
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

}  // namespace comanip::can::dbc
