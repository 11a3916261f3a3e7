#pragma once
// A loop over a fixed small count written out at compile time: static_for<N>(f) calls f(i) for
// i = 0, 1, …, N − 1 in order, each i a std::integral_constant<std::size_t, i> (it converts to
// its value; each call is a function of its own, called once, which GCC inlines). The control step's loops (four joints, six gauges) take this form so that each
// iteration's values stay in registers and no counter or memory-indexed local is kept: GCC's -O2
// does not unroll a loop on its own (docs/target-benchmarks.md §1). Plain C++: a fold over an index
// sequence, the same order and arithmetic as the loop it replaces.
#include <cstddef>
#include <type_traits>
#include <utility>

namespace comanip::math {

template <std::size_t N, class F>
constexpr void static_for(F&& f) {
  [&]<std::size_t... i>(std::index_sequence<i...>) {
    (f(std::integral_constant<std::size_t, i>{}), ...);
  }(std::make_index_sequence<N>{});
}

}  // namespace comanip::math
