// The runner and the assertion reports of minitest.hpp, and a printf for the tests, all over
// semihosting (SYS_WRITE0).
#include "tests/target/minitest.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "board/qemu_netduinoplus2/semihosting.hpp"
#include "board/qemu_netduinoplus2/text_format.hpp"

namespace minitest {
namespace {

// One line of output, handed to the host at '\n' or when full (one semihosting call a line).
char g_line[256];
std::size_t g_line_len = 0;

Registration* g_first = nullptr;
Registration* g_last = nullptr;
bool g_current_failed = false;

}  // namespace

void flush() noexcept {
  if (g_line_len == 0) return;
  g_line[g_line_len] = '\0';
  comanip::board::semihosting::write0(g_line);
  g_line_len = 0;
}

void write(const char* s, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    g_line[g_line_len++] = s[i];
    if (s[i] == '\n' || g_line_len + 1 >= sizeof g_line) flush();
  }
}

void write(const char* s) noexcept { write(s, std::strlen(s)); }

// ---- Message ---------------------------------------------------------------------------------

void Message::append(const char* s) noexcept {
  while (*s != '\0' && len_ + 1 < sizeof buf_) buf_[len_++] = *s++;
  buf_[len_] = '\0';
}

void Message::append_char(char c) noexcept {
  const char s[2] = {c, '\0'};
  append(s);
}

void Message::append_int(long long v) noexcept {
  char s[32];
  (void)comanip::board::text::format(s, sizeof s, "%lld", v);
  append(s);
}

void Message::append_uint(unsigned long long v) noexcept {
  char s[32];
  (void)comanip::board::text::format(s, sizeof s, "%llu", v);
  append(s);
}

void Message::append_hex(unsigned long long v) noexcept {
  char s[32];
  (void)comanip::board::text::format(s, sizeof s, "0x%llx", v);
  append(s);
}

void Message::append_double(double v, int significant_digits) noexcept {
  char s[48];
  (void)comanip::board::text::format(s, sizeof s, "%.*g", significant_digits, v);
  append(s);
}

// ---- registry and runner ---------------------------------------------------------------------

Registration::Registration(const char* suite_name, const char* test_name, void (*test_body)()) noexcept
    : suite(suite_name), name(test_name), body(test_body) {
  if (g_last == nullptr) {
    g_first = this;
  } else {
    g_last->next = this;
  }
  g_last = this;
}

namespace {

void print_test_line(const char* tag, const Registration& t) {
  write(tag);
  write(t.suite);
  write(".");
  write(t.name);
  write("\n");
}

const char* plural(int n) { return n == 1 ? "test" : "tests"; }

}  // namespace

Summary run_all_tests() noexcept {
  Summary s;
  int suites = 0;
  const char* last_suite = nullptr;
  for (const Registration* t = g_first; t != nullptr; t = t->next) {
    ++s.total;
    if (last_suite == nullptr || std::strcmp(last_suite, t->suite) != 0) ++suites;
    last_suite = t->suite;
  }
  char line[160];
  (void)comanip::board::text::format(line, sizeof line,
                                     "[==========] Running %d %s from %d test suite%s.\n", s.total,
                                     plural(s.total), suites, suites == 1 ? "" : "s");
  write(line);
  for (Registration* t = g_first; t != nullptr; t = t->next) {
    print_test_line("[ RUN      ] ", *t);
    g_current_failed = false;
    t->body();
    t->failed = g_current_failed;
    if (g_current_failed) {
      ++s.failed;
      print_test_line("[  FAILED  ] ", *t);
    } else {
      ++s.passed;
      print_test_line("[       OK ] ", *t);
    }
  }
  (void)comanip::board::text::format(line, sizeof line, "[==========] %d %s from %d test suite%s ran.\n",
                                     s.total, plural(s.total), suites, suites == 1 ? "" : "s");
  write(line);
  (void)comanip::board::text::format(line, sizeof line, "[  PASSED  ] %d %s.\n", s.passed,
                                     plural(s.passed));
  write(line);
  if (s.failed != 0) {
    (void)comanip::board::text::format(line, sizeof line, "[  FAILED  ] %d %s, listed below:\n",
                                       s.failed, plural(s.failed));
    write(line);
    for (const Registration* t = g_first; t != nullptr; t = t->next) {
      if (t->failed) print_test_line("[  FAILED  ] ", *t);
    }
  }
  (void)comanip::board::text::format(line, sizeof line, "minitest: %d passed, %d failed, %d total\n",
                                     s.passed, s.failed, s.total);
  write(line);
  flush();
  return s;
}

// ---- assertion reports -----------------------------------------------------------------------

void report_failure(Location where) noexcept {
  g_current_failed = true;
  char line[200];
  (void)comanip::board::text::format(line, sizeof line, "%s:%d: Failure\n", where.file, where.line);
  write(line);
}

void print_line(const Message& m) noexcept {
  write(m.c_str());
  write("\n");
}

bool check_bool(Location where, const char* expr, bool value, bool expected) noexcept {
  if (value == expected) return true;
  report_failure(where);
  Message m;
  m << "Value of: " << expr << "\n  Actual: " << (value ? "true" : "false")
    << "\nExpected: " << (expected ? "true" : "false");
  print_line(m);
  return false;
}

bool check_near(Location where, const char* ea, const char* eb, const char* etol, double a,
                double b, double tol) noexcept {
  const double diff = std::fabs(a - b);
  if (diff <= tol) return true;  // false for NaN, as GoogleTest
  report_failure(where);
  Message m;
  m << "The difference between " << ea << " and " << eb << " is ";
  m.print(diff, 0);
  m << ", which exceeds " << etol << ", where\n" << ea << " evaluates to ";
  m.print(a, 0);
  m << ",\n" << eb << " evaluates to ";
  m.print(b, 0);
  m << ", and\n" << etol << " evaluates to ";
  m.print(tol, 0);
  m << ".";
  print_line(m);
  return false;
}

namespace {

// GoogleTest's FloatingPoint<T>::AlmostEquals: not NaN, and at most 4 ULPs apart, counting on
// the biased (sign-magnitude to offset) representation so that -0 and +0 are 0 ULPs apart.
template <class Bits, class F>
bool almost_equal(F a, F b) {
  if (std::isnan(a) || std::isnan(b)) return false;
  Bits ua, ub;
  std::memcpy(&ua, &a, sizeof a);
  std::memcpy(&ub, &b, sizeof b);
  constexpr Bits kSign = Bits{1} << (sizeof(Bits) * 8 - 1);
  const auto biased = [](Bits u) { return (u & kSign) != 0 ? ~u + 1 : kSign | u; };
  const Bits x = biased(ua), y = biased(ub);
  return (x >= y ? x - y : y - x) <= 4;
}

template <class F>
bool report_fp_eq(Location where, const char* ea, const char* eb, F a, F b) {
  report_failure(where);
  Message m;
  m << "Expected equality of these values:\n  " << ea << "\n    Which is: ";
  m.print(a, 0);
  m << "\n  " << eb << "\n    Which is: ";
  m.print(b, 0);
  m << "\n(within 4 ULPs)";
  print_line(m);
  return false;
}

}  // namespace

bool check_float_eq(Location where, const char* ea, const char* eb, float a, float b) noexcept {
  if (almost_equal<std::uint32_t>(a, b)) return true;
  return report_fp_eq(where, ea, eb, a, b);
}

bool check_double_eq(Location where, const char* ea, const char* eb, double a, double b) noexcept {
  if (almost_equal<std::uint64_t>(a, b)) return true;
  return report_fp_eq(where, ea, eb, a, b);
}

bool check_streq(Location where, const char* ea, const char* eb, const char* a, const char* b,
                 bool expect_equal) noexcept {
  const bool equal = (a == nullptr || b == nullptr) ? a == b : std::strcmp(a, b) == 0;
  if (equal == expect_equal) return true;
  report_failure(where);
  Message m;
  m << (expect_equal ? "Expected equality of these values:\n  " : "Expected inequality of:\n  ")
    << ea << "\n    Which is: ";
  if (a == nullptr) {
    m << "NULL";
  } else {
    m << '"' << a << '"';
  }
  m << "\n  " << eb << "\n    Which is: ";
  if (b == nullptr) {
    m << "NULL";
  } else {
    m << '"' << b << '"';
  }
  print_line(m);
  return false;
}

bool fail(Location where, const char* what) noexcept {
  report_failure(where);
  Message m;
  m << what;
  print_line(m);
  return false;
}

}  // namespace minitest

// ---- no heap ----------------------------------------------------------------------------------
// The test sources are compiled for the target with malloc, calloc, realloc and free renamed to
// these traps (tests/target/CMakeLists.txt): Eigen's dynamic-size code paths (say, the 6×6
// double inverse a sensing test takes as its reference, which solves through
// triangular_solve_matrix) reference malloc for workspaces that fixed sizes never use, and the
// board's link refuses a heap outright (linker/stm32f405xg_sections.ld). A call that does happen
// is reported and ends the emulation with status 121.
namespace {
[[noreturn]] void heap_used(const char* what) {
  minitest::write("\nheap use in a target test image (");
  minitest::write(what);
  minitest::write("): the firmware and its tests must not allocate\n");
  minitest::flush();
  comanip::board::semihosting::exit(121);
}
}  // namespace

extern "C" void* comanip_target_malloc(std::size_t) { heap_used("malloc"); }
extern "C" void* comanip_target_calloc(std::size_t, std::size_t) { heap_used("calloc"); }
extern "C" void* comanip_target_realloc(void*, std::size_t) { heap_used("realloc"); }
extern "C" void comanip_target_free(void* p) {
  if (p != nullptr) heap_used("free");
}

// ---- printf for the tests --------------------------------------------------------------------
// The tests print a few results with std::printf. newlib's printf needs a FILE and so a heap;
// these replace it (and puts/putchar, which GCC substitutes for simple printf calls), writing to
// the same semihosted output as the runner. Output longer than 512 characters per call is cut.
extern "C" int printf(const char* fmt, ...) {
  char buf[512];
  std::va_list args;
  va_start(args, fmt);
  const std::size_t n = comanip::board::text::vformat(buf, sizeof buf, fmt, args);
  va_end(args);
  minitest::write(buf, n);
  return static_cast<int>(n);
}

extern "C" int puts(const char* s) {
  minitest::write(s);
  minitest::write("\n");
  return 1;
}

extern "C" int putchar(int c) {
  const char ch = static_cast<char>(c);
  minitest::write(&ch, 1);
  return c;
}
