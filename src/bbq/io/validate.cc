#include "bbq/io/validate.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "bbq/io/errors.h"

namespace bbq {
namespace {

bool IsDigit(char c) {
  return c >= '0' && c <= '9';
}

// [+-]digits[.digits][(e|E)[+-]digits], with digits on at least one side of the point.
bool IsDecimalReal(const std::string& s) {
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < s.size() && IsDigit(s[i])) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && IsDigit(s[i])) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exp_digits = 0;
    while (i < s.size() && IsDigit(s[i])) ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  return i == s.size();
}

// [+-]digits
bool IsDecimalInteger(const std::string& s) {
  size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i)
    if (!IsDigit(s[i])) return false;
  return true;
}

// A value as it is quoted in a refusal: long or multi-line text is cut, control characters are
// shown as '?', so the refusal stays one readable line.
std::string Quote(const std::string& text) {
  constexpr size_t kMax = 60;
  std::string out;
  for (size_t i = 0; i < text.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
  }
  if (text.size() > kMax) out += "...";
  return out;
}

// A declared range's end as an integer bound, saturated (ranges are never near 2^63).
long long IntegerBound(double x, bool upper) {
  constexpr double kBig = 9.2e18;
  if (x <= -kBig) return std::numeric_limits<long long>::min();
  if (x >= kBig) return std::numeric_limits<long long>::max();
  return static_cast<long long>(upper ? std::floor(x) : std::ceil(x));
}

}  // namespace

std::string FormatNumber(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

std::string NumberRange::Describe() const {
  const std::string u = (unit.empty() || unit == "-") ? "" : unit;
  if (std::isinf(lo) && std::isinf(hi))
    return std::string(integer ? "an integer" : "a finite number") +
           (u.empty() ? "" : " (" + u + ")");
  auto num = [&](double x) {
    return integer && std::abs(x) < 9e15 ? std::to_string(static_cast<long long>(x))
                                         : FormatNumber(x);
  };
  return std::string(integer ? "an integer in " : "") + "[" + num(lo) + ", " + num(hi) + "]" +
         (u.empty() ? "" : " " + u);
}

void RefuseValue(const std::string& source, const std::string& value, const std::string& allowed) {
  throw UsageError(source + " '" + Quote(value) + "' is invalid; allowed: " + allowed);
}

long long ParseInteger(const std::string& text, const std::string& source, long long lo,
                       long long hi, const std::string& unit) {
  const NumberRange range{static_cast<double>(lo), static_cast<double>(hi), unit, true};
  if (!IsDecimalInteger(text)) RefuseValue(source, text, range.Describe());
  const char* begin = text.data() + (text[0] == '+' ? 1 : 0);
  const char* end = text.data() + text.size();
  long long n = 0;
  const auto [ptr, ec] = std::from_chars(begin, end, n);  // out of long long: ec is set
  if (ec != std::errc() || ptr != end || n < lo || n > hi)
    RefuseValue(source, text, range.Describe());
  return n;
}

double ParseNumber(const std::string& text, const std::string& source, const NumberRange& range) {
  if (range.integer) {
    try {
      return static_cast<double>(ParseInteger(text, source, IntegerBound(range.lo, false),
                                              IntegerBound(range.hi, true), range.unit));
    } catch (const UsageError&) {
      RefuseValue(source, text, range.Describe());  // the range as declared, not as rounded
    }
  }
  if (!IsDecimalReal(text)) RefuseValue(source, text, range.Describe());
  // strtod in the "C" locale (bbq never calls setlocale): the grammar above is all it sees.
  const double x = std::strtod(text.c_str(), nullptr);
  if (!std::isfinite(x) || !(x >= range.lo && x <= range.hi))
    RefuseValue(source, text, range.Describe());
  return x;
}

double ParseReal(const std::string& text, const std::string& source, double lo, double hi,
                 const std::string& unit) {
  return ParseNumber(text, source, NumberRange{lo, hi, unit, false});
}

std::string DescribeChoices(std::initializer_list<const char*> allowed) {
  std::string s = "one of: ";
  bool first = true;
  for (const char* a : allowed) {
    s += (first ? "" : ", ") + std::string(a);
    first = false;
  }
  return s;
}

const std::string& CheckChoice(const std::string& text, const std::string& source,
                               std::initializer_list<const char*> allowed) {
  for (const char* a : allowed)
    if (text == a) return text;
  RefuseValue(source, text, DescribeChoices(allowed));
}

}  // namespace bbq
