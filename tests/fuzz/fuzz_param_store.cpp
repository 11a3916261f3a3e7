// Fuzz target param_store: the stored parameters' decoder (firmware/app/param_store_format.hpp):
// what the board reads from its two flash sectors at boot. The input is the two sectors' first
// words (little-endian; what is missing reads erased, 0xFFFFFFFF), on a RAM flash.
//   - param_store::decode on each sector: a record it calls valid has every value finite and in
//     its parameter's range;
//   - ParamStoreAB::load picks a valid record, the newest by sequence;
//   - a save after that load succeeds (RAM flash), goes to the other sector with the next
//     sequence, and a load then gives back the set saved, bit for bit;
//   - and the flash's older sector — the newest valid copy before the save — is untouched.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/app/param_store_format.hpp"
#include "firmware/can/can_params.hpp"
#include "tests/fuzz/fuzz_support.hpp"
#include "tests/fuzz/ram_flash.hpp"

namespace comanip::fuzz {
namespace {

bool same_bits(const app::CanParamSet& a, const app::CanParamSet& b) {
  bool same = true;
  can::for_each_param<app::kJoints>(a, [&](std::uint8_t i, const law::GainSpec&, const float& v, int) {
    const float* w = can::param_value<app::kJoints>(b, i);
    if (w == nullptr || std::bit_cast<std::uint32_t>(v) != std::bit_cast<std::uint32_t>(*w)) same = false;
  });
  return same;
}

void check_values(const app::CanParamSet& set) {
  can::for_each_param<app::kJoints>(set, [&](std::uint8_t i, const law::GainSpec& spec, const float& v, int) {
    FUZZ_CHECK(can::value_error(spec, v) == can::Reason::kOk, "a valid record holds parameter %u = %g", i,
               static_cast<double>(v));
  });
}

}  // namespace
}  // namespace comanip::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace comanip;
  using namespace comanip::fuzz;
  namespace ps = app::param_store;
  const std::uint32_t n = ps::record_words();
  RamFlash flash;
  Bytes in(data, size);
  for (int s = 0; s < 2; ++s) {
    for (std::uint32_t w = 0; w < n; ++w) {
      if (in.left() >= 4) flash.sectors[static_cast<std::size_t>(s)][w] = in.u32();
    }
  }
  std::uint32_t sequences[2] = {0, 0};
  bool valid[2] = {false, false};
  for (int s = 0; s < 2; ++s) {
    app::CanParamSet set{};
    const ps::RecordStatus st = ps::decode(flash.sectors[static_cast<std::size_t>(s)].data(), set, sequences[s]);
    (void)ps::to_string(st);
    valid[s] = st == ps::RecordStatus::kValid;
    if (valid[s]) check_values(set);
  }
  app::ParamStoreAB store(flash);
  app::CanParamSet loaded{};
  const app::ParamStoreScan scan = store.load(loaded);
  FUZZ_CHECK(scan.newest == -1 || valid[scan.newest], "load picked sector %d, which does not decode", scan.newest);
  FUZZ_CHECK(scan.newest != -1 || (!valid[0] && !valid[1]), "load found none of two sectors with a valid record");
  if (valid[0] && valid[1]) {
    const int newest = ps::newer(sequences[1], sequences[0]) ? 1 : 0;
    FUZZ_CHECK(scan.newest == newest, "load picked %d of sequences %u, %u", scan.newest, sequences[0], sequences[1]);
  }
  if (scan.newest < 0) return 0;
  check_values(loaded);
  const auto keep = flash.sectors[static_cast<std::size_t>(scan.newest)];
  FUZZ_CHECK(store.save(loaded) == can::Reason::kOk, "save failed: %s", ps::to_string(store.last_error()));
  FUZZ_CHECK(store.last_sector() == 1 - scan.newest && store.last_sequence() == sequences[scan.newest] + 1u,
             "saved to sector %d with sequence %u", store.last_sector(), store.last_sequence());
  FUZZ_CHECK(std::memcmp(keep.data(), flash.sectors[static_cast<std::size_t>(scan.newest)].data(), sizeof keep) == 0,
             "the save touched the newest valid copy");
  app::CanParamSet back{};
  const app::ParamStoreScan again = store.load(back);
  FUZZ_CHECK(again.newest == 1 - scan.newest && same_bits(back, loaded), "the saved set does not load back");
  return 0;
}
