// The validation layer (io/validate.h): accepted and refused forms, and the one-line refusal
// that names the source, the value and the allowed range.
#include <gtest/gtest.h>

#include <string>

#include "bbq/io/errors.h"
#include "bbq/io/validate.h"

namespace bbq {
namespace {

// The refusal of `parse` (empty if it accepted the value).
template <class F>
std::string Refusal(F parse) {
  try {
    parse();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

std::string RealRefusal(const std::string& text, double lo = -1e300, double hi = 1e300) {
  return Refusal([&] { ParseReal(text, "src", lo, hi, "m"); });
}
std::string IntegerRefusal(const std::string& text, long long lo = 0, long long hi = 1000000000) {
  return Refusal([&] { ParseInteger(text, "src", lo, hi); });
}

TEST(Validate, AcceptsPlainDecimalReals) {
  EXPECT_EQ(ParseReal("5", "s", 0, 20, "ms"), 5.0);
  EXPECT_EQ(ParseReal("-0.5", "s", -1, 1, "m"), -0.5);
  EXPECT_EQ(ParseReal("+1", "s", -1, 1, "m"), 1.0);
  EXPECT_EQ(ParseReal("1e-3", "s", 0, 1, "s"), 1e-3);
  EXPECT_EQ(ParseReal("1E+2", "s", 0, 1000, "s"), 100.0);
  EXPECT_EQ(ParseReal(".5", "s", 0, 1, "m"), 0.5);
  EXPECT_EQ(ParseReal("5.", "s", 0, 10, "m"), 5.0);
  EXPECT_EQ(ParseReal("0", "s", 0, 0, "m"), 0.0);  // closed range: the ends are allowed
  EXPECT_EQ(ParseReal("20", "s", 0, 20, "ms"), 20.0);
}

TEST(Validate, RefusesWhatIsNotAFiniteDecimalNumber) {
  for (const char* bad : {"", " 5", "5 ", "nan", "NaN", "inf", "-inf", "0x10", "1e400", "-1e400",
                          "1,5", "5ms", "--5", "1e", ".", "e5", "+", "1.2.3", "5\n"}) {
    const std::string e = RealRefusal(bad);
    EXPECT_NE(e.find("src '"), std::string::npos) << "'" << bad << "' accepted: " << e;
    EXPECT_NE(e.find("is invalid; allowed: "), std::string::npos) << e;
  }
}

TEST(Validate, RefusalNamesSourceValueAndRangeWithUnit) {
  EXPECT_EQ(Refusal([] { ParseReal("-5", "bbq sim: --latency-ms", 0, 20, "ms"); }),
            "bbq sim: --latency-ms '-5' is invalid; allowed: [0, 20] ms");
  EXPECT_EQ(Refusal([] { ParseReal("20.5", "bbq sim: --latency-ms", 0, 20, "ms"); }),
            "bbq sim: --latency-ms '20.5' is invalid; allowed: [0, 20] ms");
  // A dimensionless range prints no unit.
  EXPECT_EQ(Refusal([] { ParseReal("2", "x =", 0, 1, "-"); }),
            "x = '2' is invalid; allowed: [0, 1]");
}

TEST(Validate, IntegersMustBeWrittenAsIntegersAndInRange) {
  EXPECT_EQ(ParseInteger("0", "s", 0, 1000000000), 0);
  EXPECT_EQ(ParseInteger("1000000000", "s", 0, 1000000000), 1000000000);
  EXPECT_EQ(ParseInteger("+7", "s", 0, 10), 7);
  EXPECT_EQ(ParseInteger("-3", "s", -5, 5), -3);
  EXPECT_EQ(ParseInteger("4294967295", "s", 0, 4294967295LL), 4294967295LL);
  for (const char* bad : {"1e20", "3.5", "1.0", "0x10", "", " 1", "1 ", "nan", "-1", "1000000001",
                          "99999999999999999999999", "--1", "+", "1e3"}) {
    const std::string e = IntegerRefusal(bad);
    EXPECT_NE(e.find("allowed: an integer in [0, 1000000000]"), std::string::npos)
        << "'" << bad << "' accepted: " << e;
  }
  EXPECT_EQ(Refusal([] { ParseInteger("1e20", "cases.csv:7: column 9 (seed) =", 0, 1000000000); }),
            "cases.csv:7: column 9 (seed) = '1e20' is invalid; allowed: an integer in [0, "
            "1000000000]");
}

TEST(Validate, ParseNumberHonoursTheIntegerFlagAndTheDeclaredRange) {
  const NumberRange knots{5, 200, "-", true};
  EXPECT_EQ(ParseNumber("20", "k", knots), 20.0);
  EXPECT_NE(Refusal([&] { ParseNumber("20.0", "k", knots); }).find("an integer in [5, 200]"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { ParseNumber("4", "k", knots); }).find("'4'"), std::string::npos);
  const NumberRange any{};
  EXPECT_EQ(any.Describe(), "a finite number");
  EXPECT_EQ(ParseNumber("-1e300", "k", any), -1e300);
  EXPECT_NE(Refusal([&] { ParseNumber("inf", "k", any); }).find("a finite number"),
            std::string::npos);
  EXPECT_EQ((NumberRange{0, 20, "ms", false}).Describe(), "[0, 20] ms");
  EXPECT_EQ((NumberRange{1, 16, "knots", true}).Describe(), "an integer in [1, 16] knots");
}

TEST(Validate, ChoicesListTheAllowedWords) {
  EXPECT_EQ(CheckChoice("ipopt", "s", {"fast", "ipopt"}), "ipopt");
  EXPECT_EQ(Refusal([] {
              CheckChoice("foo", "bbq plan: --solver", {"fast", "ipopt"});
            }),
            "bbq plan: --solver 'foo' is invalid; allowed: one of: fast, ipopt");
  EXPECT_NE(Refusal([] { CheckChoice("Fast", "s", {"fast", "ipopt"}); }), "");  // exact words
}

TEST(Validate, RefusalIsOneShortLineWhateverTheValue) {
  std::string hostile(5000, '9');
  hostile += "\n;rm -rf x\r\x01";  // appended, not `+`: GCC 12's -Warray-bounds false positive
  const std::string e = RealRefusal(hostile, 0, 1);
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_EQ(e.find('\r'), std::string::npos) << e;
  EXPECT_LT(e.size(), 200u) << e;
  EXPECT_NE(e.find("..."), std::string::npos) << e;
}

}  // namespace
}  // namespace bbq
