#pragma once
// minitest: the subset of GoogleTest that tests/unit uses, for the emulated Cortex-M4F
// (docs/target-benchmarks.md: GoogleTest needs the full C++ runtime; the same test sources run
// under GoogleTest on the host and under this runner on QEMU's netduinoplus2). Reached through
// tests/target/include/gtest/gtest.h, so a test source needs no change.
//
// Provided: TEST(Suite, Name); EXPECT_/ASSERT_ TRUE FALSE EQ NE LT LE GT GE NEAR FLOAT_EQ
// DOUBLE_EQ STREQ STRNE; FAIL, ADD_FAILURE, SUCCEED; `<<` messages of strings, characters,
// booleans, integers, floating point, enums, pointers and Eigen matrices/expressions. Semantics as
// GoogleTest's: ASSERT_ returns from the current (void) function, EXPECT_ continues; FLOAT_EQ
// is "within 4 ULPs"; NEAR fails on NaN. Not provided: fixtures (TEST_F), parameterised tests,
// death tests, gmock, printers for user types (those print as "<unprintable>").
//
// Output goes through semihosting (SYS_WRITE0, QEMU's stderr): "[ RUN      ]", failures with
// file:line, "[       OK ]" / "[  FAILED  ]", GoogleTest's summary, and a last line
// "minitest: <passed> passed, <failed> failed, <total> total" for scripts. The runner's exit
// status (SYS_EXIT_EXTENDED) is the number of failed tests (at most 100), 0 when all pass, and
// 101 if no test was registered. printf/puts/putchar are provided too (minitest.cpp), without
// newlib's stdio, which would need a heap.
//
// A system header like GoogleTest's, so that the comparisons inside its templates (mixed signs,
// float against double) are not reported against the test's warning flags.
#pragma GCC system_header

// What the test sources get through <gtest/gtest.h> on the host without including it themselves
// (GoogleTest pulls in much of the standard library): the headers a range-for over a braced list
// and numeric_limits need.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <type_traits>
#include <utility>

namespace minitest {

// ---- output --------------------------------------------------------------------------------
void write(const char* s) noexcept;                     // buffered, flushed at '\n'
void write(const char* s, std::size_t n) noexcept;
void flush() noexcept;

// ---- messages --------------------------------------------------------------------------------
class Message {
 public:
  Message() = default;
  Message(const Message& other) { append(other.c_str()); }
  Message& operator=(const Message&) = delete;

  template <class T>
  Message& operator<<(const T& value) {
    print(value, kStreamDigits);
    return *this;
  }
  Message& operator<<(const char* s) {
    append(s == nullptr ? "(null)" : s);
    return *this;
  }

  const char* c_str() const { return buf_; }
  std::size_t size() const { return len_; }

  void append(const char* s) noexcept;
  void append_char(char c) noexcept;
  void append_int(long long v) noexcept;
  void append_uint(unsigned long long v) noexcept;
  void append_hex(unsigned long long v) noexcept;
  void append_double(double v, int significant_digits) noexcept;

  // Digits of floating-point values: in `<<` messages as std::ostream's default (6), in the
  // values an assertion reports as GoogleTest does (enough to round-trip: 9 float, 17 double).
  static constexpr int kStreamDigits = -1;

  template <class T>
  void print(const T& value, int digits);

 private:
  char buf_[320] = {};
  std::size_t len_ = 0;
};

template <class T>
concept EigenLike = requires(const T& m) {
  m.rows();
  m.cols();
  m.coeff(0, 0);
};

template <class T>
void Message::print(const T& value, int digits) {
  using U = std::remove_cv_t<T>;
  if constexpr (std::is_same_v<U, bool>) {
    append(value ? "true" : "false");
  } else if constexpr (std::is_same_v<U, char>) {
    append_char(value);
  } else if constexpr (std::is_enum_v<U>) {
    append_int(static_cast<long long>(value));
  } else if constexpr (std::is_integral_v<U> && std::is_signed_v<U>) {
    append_int(static_cast<long long>(value));
  } else if constexpr (std::is_integral_v<U>) {
    append_uint(static_cast<unsigned long long>(value));
  } else if constexpr (std::is_floating_point_v<U>) {
    const int d = digits != kStreamDigits ? digits : 6;
    append_double(static_cast<double>(value),
                  digits == 0 ? (std::is_same_v<U, float> ? 9 : 17) : d);
  } else if constexpr (std::is_array_v<U> &&
                       std::is_same_v<std::remove_cv_t<std::remove_extent_t<U>>, char>) {
    append(value);
  } else if constexpr (std::is_same_v<U, std::nullptr_t>) {
    append("(nullptr)");
  } else if constexpr (std::is_pointer_v<U>) {
    if constexpr (std::is_same_v<std::remove_cv_t<std::remove_pointer_t<U>>, char>) {
      append(value == nullptr ? "(null)" : value);
    } else {
      append_hex(reinterpret_cast<std::uintptr_t>(value));
    }
  } else if constexpr (EigenLike<U>) {
    // As Eigen's operator<< lays it out on one line: coefficients by a space, rows by "; ".
    for (decltype(value.rows()) r = 0; r < value.rows(); ++r) {
      if (r != 0) append("; ");
      for (decltype(value.cols()) c = 0; c < value.cols(); ++c) {
        if (c != 0) append_char(' ');
        print(value.coeff(r, c), digits);
      }
    }
  } else {
    append("<unprintable>");
  }
}

// ---- test registry ---------------------------------------------------------------------------
struct Registration {
  // Not constexpr: the constructor must run (from .init_array) to link the test in.
  Registration(const char* suite, const char* name, void (*body)()) noexcept;
  const char* suite;
  const char* name;
  void (*body)();
  Registration* next = nullptr;
  bool failed = false;
};

struct Summary {
  int total = 0;
  int passed = 0;
  int failed = 0;
};

// Runs every registered test in registration order and prints GoogleTest's summary.
Summary run_all_tests() noexcept;

// ---- assertion machinery ---------------------------------------------------------------------
struct Location {
  const char* file;
  int line;
};

// Prints "file:line: Failure" and marks the running test failed.
void report_failure(Location where) noexcept;
void print_line(const Message& m) noexcept;

// Ends an assertion's statement: prints the user's `<<` message (if any) after the failure.
struct Sink {
  void operator=(const Message& user) const noexcept {
    if (user.size() != 0) print_line(user);
  }
};

template <class A, class B>
bool report_binary(Location where, const char* op, const char* ea, const char* eb, const A& a,
                   const B& b) {
  report_failure(where);
  Message m;
  m << "Expected: (" << ea << ") " << op << " (" << eb << "), actual: ";
  m.print(a, 0);
  m << " vs ";
  m.print(b, 0);
  print_line(m);
  return false;
}

#define MINITEST_DEFINE_CMP_(fn, op)                                                          \
  template <class A, class B>                                                                 \
  bool fn(Location where, const char* ea, const char* eb, const A& a, const B& b) {           \
    if (a op b) return true;                                                                  \
    return report_binary(where, #op, ea, eb, a, b);                                           \
  }
MINITEST_DEFINE_CMP_(cmp_eq, ==)
MINITEST_DEFINE_CMP_(cmp_ne, !=)
MINITEST_DEFINE_CMP_(cmp_lt, <)
MINITEST_DEFINE_CMP_(cmp_le, <=)
MINITEST_DEFINE_CMP_(cmp_gt, >)
MINITEST_DEFINE_CMP_(cmp_ge, >=)
#undef MINITEST_DEFINE_CMP_

bool check_bool(Location where, const char* expr, bool value, bool expected) noexcept;
bool check_near(Location where, const char* ea, const char* eb, const char* etol, double a,
                double b, double tol) noexcept;
bool check_float_eq(Location where, const char* ea, const char* eb, float a, float b) noexcept;
bool check_double_eq(Location where, const char* ea, const char* eb, double a, double b) noexcept;
bool check_streq(Location where, const char* ea, const char* eb, const char* a, const char* b,
                 bool expect_equal) noexcept;
bool fail(Location where, const char* what) noexcept;

template <class A, class B, class T>
bool cmp_near(Location where, const char* ea, const char* eb, const char* etol, const A& a,
              const B& b, const T& tol) {
  return check_near(where, ea, eb, etol, static_cast<double>(a), static_cast<double>(b),
                    static_cast<double>(tol));
}
template <class A, class B>
bool cmp_float_eq(Location where, const char* ea, const char* eb, const A& a, const B& b) {
  return check_float_eq(where, ea, eb, static_cast<float>(a), static_cast<float>(b));
}
template <class A, class B>
bool cmp_double_eq(Location where, const char* ea, const char* eb, const A& a, const B& b) {
  return check_double_eq(where, ea, eb, static_cast<double>(a), static_cast<double>(b));
}

}  // namespace minitest

// ---- macros ----------------------------------------------------------------------------------
#define MINITEST_LOC_ ::minitest::Location{__FILE__, __LINE__}
// As GoogleTest's: the switch keeps an `else` of the caller from binding to the macro's `if`.
#define MINITEST_BLOCKER_ \
  switch (0)              \
  case 0:                 \
  default:
#define MINITEST_ON_FAILURE_0_ ::minitest::Sink() = ::minitest::Message()
#define MINITEST_ON_FAILURE_1_ return ::minitest::Sink() = ::minitest::Message()
#define MINITEST_CHECK_(ok, fatal) \
  MINITEST_BLOCKER_                \
  if (ok) {                        \
  } else                           \
    MINITEST_ON_FAILURE_##fatal##_

#define MINITEST_CAT2_(a, b) a##b
#define MINITEST_CAT_(a, b) MINITEST_CAT2_(a, b)
#define MINITEST_FN_(suite, name) minitest_##suite##_##name##_body
#define MINITEST_REG_(suite, name) minitest_##suite##_##name##_registration

#define TEST(suite, name)                                                                      \
  static void MINITEST_FN_(suite, name)();                                                     \
  [[maybe_unused]] static ::minitest::Registration MINITEST_REG_(suite, name){#suite, #name,   \
                                                                            &MINITEST_FN_(suite, name)}; \
  static void MINITEST_FN_(suite, name)()

#define MINITEST_BOOL_(cond, expected, fatal) \
  MINITEST_CHECK_(::minitest::check_bool(MINITEST_LOC_, #cond, static_cast<bool>(cond), expected), fatal)
#define EXPECT_TRUE(cond) MINITEST_BOOL_(cond, true, 0)
#define EXPECT_FALSE(cond) MINITEST_BOOL_(cond, false, 0)
#define ASSERT_TRUE(cond) MINITEST_BOOL_(cond, true, 1)
#define ASSERT_FALSE(cond) MINITEST_BOOL_(cond, false, 1)

#define MINITEST_CMP_(fn, a, b, fatal) \
  MINITEST_CHECK_(::minitest::fn(MINITEST_LOC_, #a, #b, (a), (b)), fatal)
#define EXPECT_EQ(a, b) MINITEST_CMP_(cmp_eq, a, b, 0)
#define EXPECT_NE(a, b) MINITEST_CMP_(cmp_ne, a, b, 0)
#define EXPECT_LT(a, b) MINITEST_CMP_(cmp_lt, a, b, 0)
#define EXPECT_LE(a, b) MINITEST_CMP_(cmp_le, a, b, 0)
#define EXPECT_GT(a, b) MINITEST_CMP_(cmp_gt, a, b, 0)
#define EXPECT_GE(a, b) MINITEST_CMP_(cmp_ge, a, b, 0)
#define ASSERT_EQ(a, b) MINITEST_CMP_(cmp_eq, a, b, 1)
#define ASSERT_NE(a, b) MINITEST_CMP_(cmp_ne, a, b, 1)
#define ASSERT_LT(a, b) MINITEST_CMP_(cmp_lt, a, b, 1)
#define ASSERT_LE(a, b) MINITEST_CMP_(cmp_le, a, b, 1)
#define ASSERT_GT(a, b) MINITEST_CMP_(cmp_gt, a, b, 1)
#define ASSERT_GE(a, b) MINITEST_CMP_(cmp_ge, a, b, 1)
#define EXPECT_FLOAT_EQ(a, b) MINITEST_CMP_(cmp_float_eq, a, b, 0)
#define ASSERT_FLOAT_EQ(a, b) MINITEST_CMP_(cmp_float_eq, a, b, 1)
#define EXPECT_DOUBLE_EQ(a, b) MINITEST_CMP_(cmp_double_eq, a, b, 0)
#define ASSERT_DOUBLE_EQ(a, b) MINITEST_CMP_(cmp_double_eq, a, b, 1)

#define MINITEST_NEAR_(a, b, tol, fatal) \
  MINITEST_CHECK_(::minitest::cmp_near(MINITEST_LOC_, #a, #b, #tol, (a), (b), (tol)), fatal)
#define EXPECT_NEAR(a, b, tol) MINITEST_NEAR_(a, b, tol, 0)
#define ASSERT_NEAR(a, b, tol) MINITEST_NEAR_(a, b, tol, 1)

#define MINITEST_STR_(a, b, equal, fatal) \
  MINITEST_CHECK_(::minitest::check_streq(MINITEST_LOC_, #a, #b, (a), (b), equal), fatal)
#define EXPECT_STREQ(a, b) MINITEST_STR_(a, b, true, 0)
#define ASSERT_STREQ(a, b) MINITEST_STR_(a, b, true, 1)
#define EXPECT_STRNE(a, b) MINITEST_STR_(a, b, false, 0)
#define ASSERT_STRNE(a, b) MINITEST_STR_(a, b, false, 1)

#define ADD_FAILURE() MINITEST_CHECK_(::minitest::fail(MINITEST_LOC_, "Failed"), 0)
#define FAIL() MINITEST_CHECK_(::minitest::fail(MINITEST_LOC_, "Failed"), 1)
#define SUCCEED() static_cast<void>(0)
