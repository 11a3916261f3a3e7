#pragma once
// A board client talking to the fake board on simulated time, the fixture most of comanip-can's
// tests start from. The first token is fixed per test file so that the frames a test checks byte
// by byte do not depend on the client's random token.
#include <cstdint>

#include "fake_board.hpp"
#include "host_tools/can/tool/board_client.hpp"

namespace comanip::can_tool::test {

template <std::uint8_t kFirstToken>
struct ClientRig {
  FakeClock clock;
  FakeBoard board{clock};
  BoardClient client{board, clock, ClientOptions{1, 0.1, 2, kFirstToken}};
};

}  // namespace comanip::can_tool::test
