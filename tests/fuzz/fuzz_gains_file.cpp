// Fuzz target gains_file: comanip-passivity's gains file (host_tools/passivity/gains_file.hpp)
// through load_gains_file and toml++, then check_ranges (the firmware's range checks) on what it
// read. load_gains_file takes a path: the input is written to an anonymous in-memory file
// (memfd) and read back through /proc/self/fd, so no disk is touched. A file gives the gains or
// a message; never a crash, undefined behaviour or an exception.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "host_tools/passivity/gains_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace comanip;
  static const int fd = memfd_create("fuzz_gains", 0);
  FUZZ_CHECK(fd >= 0, "memfd_create failed");
  FUZZ_CHECK(ftruncate(fd, 0) == 0 && pwrite(fd, data, size, 0) == static_cast<ssize_t>(size), "memfd write");
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  host::PassivityInput in{};
  const std::string error = host::load_gains_file(path, in);
  if (error.empty()) (void)host::check_ranges(in);
  return 0;
}
