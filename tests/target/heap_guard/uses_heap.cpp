// A minimal image for the link-time heap guard (heap_guard_check.cmake): a vector table of the
// size the linker script asserts, and a reset handler that calls malloc when COMANIP_USE_HEAP is
// defined. Linked with the board's script it must fail with the guard's message; without the call
// it must link, so that the failure is the heap's and nothing else's.
#include <cstdlib>

[[gnu::section(".isr_vector"), gnu::used]] const unsigned g_vectors[98] = {};

void* volatile g_block;

extern "C" [[gnu::used]] void Reset_Handler() {
#ifdef COMANIP_USE_HEAP
  g_block = std::malloc(16);
#endif
  for (;;) {
  }
}
