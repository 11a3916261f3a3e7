// main() of a target unit-test image: runs every test linked in and ends the emulation with the
// number of failed tests as QEMU's exit status (0: all passed; 101: no test at all).
#include "board/qemu_netduinoplus2/semihosting.hpp"
#include "tests/target/minitest.hpp"

int main() {
  const minitest::Summary s = minitest::run_all_tests();
  int status = s.failed < 100 ? s.failed : 100;
  if (s.total == 0) status = 101;
  comanip::board::semihosting::exit(status);
}
