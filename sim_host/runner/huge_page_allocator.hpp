#pragma once
// An allocator for the runner's few large per-run buffers (RunMetrics: ε_τ at every control step,
// 3.2 MB for the paper's 20 s at 10 kHz; the output-rate samples, 3 MB). Fresh memory is mapped
// page by page as it is first written: with 4 KiB pages that is ~1,500 page faults a run, which
// cost ~8 % of a run's CPU time (docs/simulation.md, "Speed"). A buffer of 2 MiB or more is
// therefore allocated 2 MiB-aligned, rounded up to whole 2 MiB, and advised for transparent huge
// pages (Linux, madvise(MADV_HUGEPAGE)): a handful of faults instead. Where the kernel has THP
// off (or elsewhere than Linux) the advice is ignored and the buffer is an ordinary one. Smaller
// buffers come from operator new. Nothing numerical depends on it.
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace comanip::sim {

template <class T>
class HugePageAllocator {
 public:
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;

  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T) - kHugePage) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return static_cast<T*>(::operator new(bytes));
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePage) {
      ::operator delete(p);
    } else {
      std::free(p);
    }
  }

  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace comanip::sim
