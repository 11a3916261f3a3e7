// The persistent fault record: what one boot writes the next reads; power-on noise is no fault.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "firmware/app/faults.hpp"
#include "firmware/app/persistent_faults.hpp"

namespace comanip::app {
namespace {

TEST(PersistentFaults, RoundTrip) {
  PersistentFaults r{};
  FaultSnapshot out;
  EXPECT_FALSE(load_faults(r, out));  // zeroed RAM: nothing latched
  store_faults(r, {kFaultEstop | kFaultI2t, kFaultEstop, 0x4u, 0u});
  ASSERT_TRUE(load_faults(r, out));
  EXPECT_EQ(out.latched, kFaultEstop | kFaultI2t);
  EXPECT_EQ(out.first, kFaultEstop);
  EXPECT_EQ(out.i2t_motors, 0x4u);
  store_faults(r, {});  // cleared
  EXPECT_FALSE(load_faults(r, out));
}

TEST(PersistentFaults, CorruptionAndNoiseAreNotFaults) {
  PersistentFaults r{};
  store_faults(r, {kFaultOverrun, kFaultOverrun, 0u, 0u});
  FaultSnapshot out;
  PersistentFaults flipped = r;
  flipped.latched ^= kFaultEstop;  // one bit changed since it was sealed
  EXPECT_FALSE(load_faults(flipped, out));
  // Pseudo-random "power-on RAM" (xorshift32): none of 100,000 patterns passes.
  std::uint32_t x = 2463534242u;
  int passed = 0;
  for (int k = 0; k < 100000; ++k) {
    std::uint32_t w[6];
    for (std::uint32_t& v : w) {
      x ^= x << 13;
      x ^= x >> 17;
      x ^= x << 5;
      v = x;
    }
    PersistentFaults noise;
    std::memcpy(&noise, w, sizeof noise);
    passed += load_faults(noise, out) ? 1 : 0;
  }
  EXPECT_EQ(passed, 0);
}

TEST(Faults, EveryBitHasOneUniqueName) {
  std::uint32_t seen = 0;
  for (int b = 0; b < kFaultCount; ++b) {
    const std::uint32_t bit = 1u << b;
    const char* name = fault_name(bit);
    ASSERT_NE(std::strlen(name), 0u) << b;
    for (int o = 0; o < b; ++o) EXPECT_STRNE(name, fault_name(1u << o));
    seen |= bit;
  }
  EXPECT_EQ(seen, kAllFaults);
  EXPECT_STREQ(fault_name(kFaultEstop | kFaultDriver), "");
  EXPECT_EQ(lowest_fault(kFaultI2t | kFaultOverrun), kFaultI2t);
  EXPECT_EQ(lowest_fault(0u), 0u);
}

}  // namespace
}  // namespace comanip::app
