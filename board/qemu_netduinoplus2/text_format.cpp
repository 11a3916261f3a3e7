#include "board/qemu_netduinoplus2/text_format.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace comanip::board::text {
namespace {

// Output with truncation; counts only what fits.
class Out {
 public:
  Out(char* buf, std::size_t cap) : buf_(buf), cap_(cap) {}
  void put(char c) {
    if (cap_ != 0 && len_ + 1 < cap_) buf_[len_++] = c;
  }
  void put(const char* s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) put(s[i]);
  }
  void pad(char c, int n) {
    for (int i = 0; i < n; ++i) put(c);
  }
  std::size_t finish() {
    if (cap_ != 0) buf_[len_] = '\0';
    return len_;
  }

 private:
  char* buf_;
  std::size_t cap_;
  std::size_t len_ = 0;
};

struct Spec {
  bool left = false, plus = false, space = false, alt = false, zero = false;
  int width = 0;
  int precision = -1;  // -1: not given
};

// One converted field: a sign or prefix ("-", "0x"), then the body; width applies to both.
void emit(Out& o, const Spec& s, const char* prefix, const char* body, std::size_t body_len,
          bool zero_pad_allowed) {
  const std::size_t prefix_len = std::strlen(prefix);
  const int fill = s.width - static_cast<int>(prefix_len + body_len);
  if (s.left) {
    o.put(prefix, prefix_len);
    o.put(body, body_len);
    o.pad(' ', fill);
  } else if (s.zero && zero_pad_allowed) {
    o.put(prefix, prefix_len);
    o.pad('0', fill);
    o.put(body, body_len);
  } else {
    o.pad(' ', fill);
    o.put(prefix, prefix_len);
    o.put(body, body_len);
  }
}

void emit_integer(Out& o, const Spec& s, std::uint64_t magnitude, bool negative, unsigned base,
                  bool upper, bool is_signed, char conv) {
  char digits[32];
  std::size_t n = 0;
  const char* set = upper ? "0123456789ABCDEF" : "0123456789abcdef";
  for (std::uint64_t v = magnitude; v != 0; v /= base) digits[n++] = set[v % base];
  // Precision: minimum digit count (0 with a zero value prints nothing).
  const std::size_t min_digits = s.precision < 0 ? 1u : static_cast<std::size_t>(s.precision);
  char body[64];
  std::size_t len = 0;
  for (std::size_t i = n; i < min_digits && len < 40; ++i) body[len++] = '0';
  for (std::size_t i = n; i > 0; --i) body[len++] = digits[i - 1];
  if (conv == 'o' && s.alt && (len == 0 || body[0] != '0')) {  // '#': octal starts with a 0
    std::memmove(body + 1, body, len);
    body[0] = '0';
    ++len;
  }
  const char* prefix = "";
  if (is_signed) {
    prefix = negative ? "-" : (s.plus ? "+" : (s.space ? " " : ""));
  } else if (s.alt && magnitude != 0 && base == 16) {
    prefix = upper ? "0X" : "0x";
  }
  emit(o, s, prefix, body, len, s.precision < 0);
}

// Exact decimal digits of a double, by big-integer arithmetic (the value is m · 2^e exactly; its
// decimal expansion is finite). Numbers up to 2^1280 cover every double scaled for its digits.
class BigNum {
 public:
  static constexpr int kWords = 42;
  explicit BigNum(std::uint64_t v) {
    w_[0] = static_cast<std::uint32_t>(v);
    w_[1] = static_cast<std::uint32_t>(v >> 32);
  }
  void shift_left(int bits) {
    const int words = bits / 32, rest = bits % 32;
    for (int i = kWords - 1; i >= 0; --i) {
      std::uint64_t v = 0;
      const int src = i - words;
      if (src >= 0) v = static_cast<std::uint64_t>(w_[src]) << rest;
      if (rest != 0 && src - 1 >= 0) v |= w_[src - 1] >> (32 - rest);
      w_[i] = static_cast<std::uint32_t>(v);
    }
  }
  void mul_small(std::uint32_t k) {
    std::uint64_t carry = 0;
    for (std::uint32_t& x : w_) {
      const std::uint64_t v = static_cast<std::uint64_t>(x) * k + carry;
      x = static_cast<std::uint32_t>(v);
      carry = v >> 32;
    }
  }
  void sub(const BigNum& o) {  // *this >= o
    std::int64_t borrow = 0;
    for (int i = 0; i < kWords; ++i) {
      const std::int64_t v = static_cast<std::int64_t>(w_[i]) - o.w_[i] - borrow;
      borrow = v < 0 ? 1 : 0;
      w_[i] = static_cast<std::uint32_t>(v + (borrow << 32));
    }
  }
  int compare(const BigNum& o) const {
    for (int i = kWords - 1; i >= 0; --i) {
      if (w_[i] != o.w_[i]) return w_[i] < o.w_[i] ? -1 : 1;
    }
    return 0;
  }
  bool is_zero() const {
    for (const std::uint32_t x : w_) {
      if (x != 0) return false;
    }
    return true;
  }

 private:
  std::uint32_t w_[kWords] = {};
};

constexpr int kMaxDigits = 400;

// The first `count` (0..kMaxDigits) significant decimal digits of a > 0 (finite), correctly
// rounded (ties to even); returns the decimal exponent of the first digit after rounding.
// `unrounded_exponent`, if given, receives the decimal exponent of a itself (floor(log10 a)).
int significant_digits(double a, int count, char* out, int* unrounded_exponent = nullptr) {
  int binary_exponent = 0;
  const double fraction = std::frexp(a, &binary_exponent);  // a = fraction · 2^binary_exponent
  const auto mantissa = static_cast<std::uint64_t>(std::ldexp(fraction, 53));
  const int e2 = binary_exponent - 53;  // a = mantissa · 2^e2 exactly
  BigNum num(mantissa), den(1);
  if (e2 >= 0) {
    num.shift_left(e2);
  } else {
    den.shift_left(-e2);
  }
  // Scale so that 1 <= num/den < 10: E from log10, then corrected.
  int E = static_cast<int>(std::floor(std::log10(a)));
  if (E > 0) {
    for (int i = 0; i < E; ++i) den.mul_small(10);
  } else {
    for (int i = 0; i < -E; ++i) num.mul_small(10);
  }
  BigNum ten_den = den;
  ten_den.mul_small(10);
  while (num.compare(den) < 0) {
    num.mul_small(10);
    --E;
  }
  while (num.compare(ten_den) >= 0) {
    den.mul_small(10);
    ten_den.mul_small(10);
    ++E;
  }
  if (unrounded_exponent != nullptr) *unrounded_exponent = E;
  if (count == 0) return E;
  for (int i = 0; i < count; ++i) {
    int digit = 0;
    while (num.compare(den) >= 0) {
      num.sub(den);
      ++digit;
    }
    out[i] = static_cast<char>('0' + digit);
    num.mul_small(10);
  }
  // num/den is now ten times the rest: round up above half a unit, ties to even.
  BigNum twice_rest = num;
  twice_rest.mul_small(2);
  const int c = twice_rest.compare(ten_den);
  const bool up = c > 0 || (c == 0 && !num.is_zero() && ((out[count - 1] - '0') % 2 == 1));
  if (up) {
    int i = count - 1;
    while (i >= 0 && out[i] == '9') out[i--] = '0';
    if (i >= 0) {
      ++out[i];
    } else {  // 99.9 -> 100: one more order of magnitude
      out[0] = '1';
      for (int k = 1; k < count; ++k) out[k] = '0';
      ++E;
    }
  }
  return E;
}

// The decimal exponent of a > 0: floor(log10 a), exactly.
int decimal_exponent(double a) {
  int e = 0;
  (void)significant_digits(a, 0, nullptr, &e);
  return e;
}

// Fixed notation with `frac` digits after the point, of a >= 0.
std::size_t fixed_body(double a, int frac, bool alt, char* body, std::size_t cap) {
  std::size_t n = 0;
  auto put = [&](char c) {
    if (n + 1 < cap) body[n++] = c;
  };
  char d[kMaxDigits];
  int sig = 0;
  if (a != 0.0) sig = decimal_exponent(a) + 1 + frac;
  if (a == 0.0 || sig <= 0) {
    // Below one unit of the last place: 0, or one unit there if above half of it (a tie, an
    // exact power of two like 0.5 at frac 0, goes to the even 0).
    const double unit = std::pow(10.0, -frac);
    const bool one = a != 0.0 && sig == 0 && a > 0.5 * unit;
    put(one && frac == 0 ? '1' : '0');
    if (frac > 0 || alt) put('.');
    for (int i = 0; i < frac; ++i) put(one && i == frac - 1 ? '1' : '0');
    return n;
  }
  const int got = sig > kMaxDigits ? kMaxDigits : sig;
  const int e2 = significant_digits(a, got, d);
  // A carry (9.99 -> 10.0) moves the first digit up; the digit count stays, the value's last
  // digits are zeros.
  auto digit = [&](int position) -> char {  // position: decimal exponent of the digit
    const int index = e2 - position;
    return index >= 0 && index < got ? d[index] : '0';
  };
  if (e2 >= 0) {
    for (int p = e2; p >= 0; --p) put(digit(p));
  } else {
    put('0');
  }
  if (frac > 0 || alt) put('.');
  for (int p = -1; p >= -frac; --p) put(digit(p));
  return n;
}

// Exponent notation with `frac` digits after the point, of a >= 0.
std::size_t exp_body(double a, int frac, bool alt, bool upper, char* body, std::size_t cap) {
  std::size_t n = 0;
  auto put = [&](char c) {
    if (n + 1 < cap) body[n++] = c;
  };
  char d[kMaxDigits];
  const int sig = frac + 1 > kMaxDigits ? kMaxDigits : frac + 1;
  int e = 0;
  if (a == 0.0) {
    for (int i = 0; i < sig; ++i) d[i] = '0';
  } else {
    e = significant_digits(a, sig, d);
  }
  put(d[0]);
  if (frac > 0 || alt) put('.');
  for (int i = 1; i <= frac; ++i) put(i < sig ? d[i] : '0');
  put(upper ? 'E' : 'e');
  put(e < 0 ? '-' : '+');
  const int ae = e < 0 ? -e : e;
  if (ae >= 100) put(static_cast<char>('0' + ae / 100));
  put(static_cast<char>('0' + (ae / 10) % 10));
  put(static_cast<char>('0' + ae % 10));
  return n;
}

void emit_float(Out& o, Spec s, double v, char conv) {
  const bool upper = conv == 'F' || conv == 'E' || conv == 'G';
  const bool negative = std::signbit(v);
  const char* prefix = negative ? "-" : (s.plus ? "+" : (s.space ? " " : ""));
  const double a = std::fabs(v);
  if (!std::isfinite(v)) {
    const char* body = std::isnan(v) ? (upper ? "NAN" : "nan") : (upper ? "INF" : "inf");
    emit(o, s, prefix, body, 3, false);
    return;
  }
  const int precision = s.precision < 0 ? 6 : s.precision;
  char body[720];
  std::size_t len = 0;
  const char lower = static_cast<char>(conv | 0x20);
  if (lower == 'f') {
    len = fixed_body(a, precision, s.alt, body, sizeof body);
  } else if (lower == 'e') {
    len = exp_body(a, precision, s.alt, upper, body, sizeof body);
  } else {  // g: exponent X of the value rounded to P digits decides the style
    const int P = precision == 0 ? 1 : precision;
    int X = 0;
    if (a != 0.0) {
      char d[kMaxDigits];
      X = significant_digits(a, P > kMaxDigits ? kMaxDigits : P, d);
    }
    if (P > X && X >= -4) {
      len = fixed_body(a, P - 1 - X, s.alt, body, sizeof body);
    } else {
      len = exp_body(a, P - 1, s.alt, upper, body, sizeof body);
    }
    if (!s.alt) {  // strip trailing zeros of the fraction, and a bare point
      std::size_t mantissa_end = len;
      for (std::size_t i = 0; i < len; ++i) {
        if (body[i] == 'e' || body[i] == 'E') {
          mantissa_end = i;
          break;
        }
      }
      bool has_point = false;
      for (std::size_t i = 0; i < mantissa_end; ++i) has_point = has_point || body[i] == '.';
      if (has_point) {
        std::size_t cut = mantissa_end;
        while (cut > 0 && body[cut - 1] == '0') --cut;
        if (cut > 0 && body[cut - 1] == '.') --cut;
        std::memmove(body + cut, body + mantissa_end, len - mantissa_end);
        len -= mantissa_end - cut;
      }
    }
  }
  emit(o, s, prefix, body, len, true);
}

}  // namespace

std::size_t vformat(char* out, std::size_t cap, const char* fmt, std::va_list args) noexcept {
  Out o(out, cap);
  for (const char* p = fmt; *p != '\0'; ++p) {
    if (*p != '%') {
      o.put(*p);
      continue;
    }
    ++p;
    Spec s;
    for (;; ++p) {
      if (*p == '-') s.left = true;
      else if (*p == '+') s.plus = true;
      else if (*p == ' ') s.space = true;
      else if (*p == '#') s.alt = true;
      else if (*p == '0') s.zero = true;
      else break;
    }
    if (*p == '*') {
      s.width = va_arg(args, int);
      if (s.width < 0) {
        s.left = true;
        s.width = -s.width;
      }
      ++p;
    } else {
      while (*p >= '0' && *p <= '9') s.width = s.width * 10 + (*p++ - '0');
    }
    if (*p == '.') {
      ++p;
      if (*p == '*') {
        s.precision = va_arg(args, int);
        if (s.precision < 0) s.precision = -1;
        ++p;
      } else {
        s.precision = 0;
        while (*p >= '0' && *p <= '9') s.precision = s.precision * 10 + (*p++ - '0');
      }
    }
    if (s.precision > 300) s.precision = 300;
    // Length: 0 int, 1 char, 2 short, 3 long, 4 long long, 5 intmax, 6 size, 7 ptrdiff.
    int length = 0;
    if (*p == 'h') {
      length = 2;
      if (*++p == 'h') {
        length = 1;
        ++p;
      }
    } else if (*p == 'l') {
      length = 3;
      if (*++p == 'l') {
        length = 4;
        ++p;
      }
    } else if (*p == 'j') {
      length = 5;
      ++p;
    } else if (*p == 'z') {
      length = 6;
      ++p;
    } else if (*p == 't') {
      length = 7;
      ++p;
    } else if (*p == 'L') {
      ++p;
    }
    const char conv = *p;
    switch (conv) {
      case 'd':
      case 'i': {
        long long v = 0;
        switch (length) {
          case 1: v = static_cast<signed char>(va_arg(args, int)); break;
          case 2: v = static_cast<short>(va_arg(args, int)); break;
          case 3: v = va_arg(args, long); break;
          case 4: v = va_arg(args, long long); break;
          case 5: v = va_arg(args, std::intmax_t); break;
          case 6: v = static_cast<long long>(va_arg(args, std::size_t)); break;
          case 7: v = va_arg(args, std::ptrdiff_t); break;
          default: v = va_arg(args, int); break;
        }
        const bool negative = v < 0;
        const std::uint64_t magnitude =
            negative ? static_cast<std::uint64_t>(-(v + 1)) + 1u : static_cast<std::uint64_t>(v);
        emit_integer(o, s, magnitude, negative, 10, false, true, conv);
        break;
      }
      case 'u':
      case 'o':
      case 'x':
      case 'X': {
        std::uint64_t v = 0;
        switch (length) {
          case 1: v = static_cast<unsigned char>(va_arg(args, unsigned)); break;
          case 2: v = static_cast<unsigned short>(va_arg(args, unsigned)); break;
          case 3: v = va_arg(args, unsigned long); break;
          case 4: v = va_arg(args, unsigned long long); break;
          case 5: v = va_arg(args, std::uintmax_t); break;
          case 6: v = va_arg(args, std::size_t); break;
          case 7: v = static_cast<std::uint64_t>(va_arg(args, std::ptrdiff_t)); break;
          default: v = va_arg(args, unsigned); break;
        }
        const unsigned base = conv == 'u' ? 10u : (conv == 'o' ? 8u : 16u);
        emit_integer(o, s, v, false, base, conv == 'X', false, conv);
        break;
      }
      case 'p': {
        const auto v = reinterpret_cast<std::uintptr_t>(va_arg(args, void*));
        Spec ps = s;
        ps.alt = true;
        emit_integer(o, ps, v, false, 16, false, false, 'x');
        break;
      }
      case 'c': {
        const char c = static_cast<char>(va_arg(args, int));
        emit(o, s, "", &c, 1, false);
        break;
      }
      case 's': {
        const char* str = va_arg(args, const char*);
        if (str == nullptr) str = "(null)";
        std::size_t n = 0;
        while (str[n] != '\0' && (s.precision < 0 || n < static_cast<std::size_t>(s.precision))) ++n;
        emit(o, s, "", str, n, false);
        break;
      }
      case 'f':
      case 'F':
      case 'e':
      case 'E':
      case 'g':
      case 'G':
        emit_float(o, s, va_arg(args, double), conv);
        break;
      case '%':
        o.put('%');
        break;
      case '\0':
        return o.finish();
      default:  // unknown conversion: copied as is
        o.put('%');
        o.put(conv);
        break;
    }
  }
  return o.finish();
}

std::size_t format(char* out, std::size_t cap, const char* fmt, ...) noexcept {
  std::va_list args;
  va_start(args, fmt);
  const std::size_t n = vformat(out, cap, fmt, args);
  va_end(args);
  return n;
}

}  // namespace comanip::board::text
