#pragma once
// Two parameter sectors in memory with flash's rules (erased = all ones, programming only clears
// bits), for the harnesses that run firmware/app/param_store_format.hpp's ParamStoreAB.
#include <array>
#include <cstdint>

#include "firmware/app/param_store_format.hpp"

namespace comanip::fuzz {

class RamFlash final : public app::ParamFlash {
 public:
  static constexpr std::uint32_t kSectorWords = 128;  // > param_store::kMaxRecordWords
  RamFlash() {
    for (auto& s : sectors) s.fill(app::param_store::kErasedWord);
  }
  std::uint32_t sector_words() const noexcept override { return kSectorWords; }
  bool read(int s, std::uint32_t word, std::uint32_t* out, std::uint32_t n) noexcept override {
    if (!valid(s) || word > kSectorWords || n > kSectorWords - word) return false;
    for (std::uint32_t i = 0; i < n; ++i) out[i] = sectors[static_cast<std::size_t>(s)][word + i];
    return true;
  }
  bool erase(int s) noexcept override {
    if (!valid(s)) return false;
    sectors[static_cast<std::size_t>(s)].fill(app::param_store::kErasedWord);
    return true;
  }
  bool program(int s, std::uint32_t word, const std::uint32_t* words, std::uint32_t n) noexcept override {
    if (!valid(s) || word > kSectorWords || n > kSectorWords - word) return false;
    for (std::uint32_t i = 0; i < n; ++i) sectors[static_cast<std::size_t>(s)][word + i] &= words[i];
    return true;
  }
  std::array<std::array<std::uint32_t, kSectorWords>, 2> sectors{};

 private:
  static bool valid(int s) { return s == 0 || s == 1; }
};

}  // namespace comanip::fuzz
