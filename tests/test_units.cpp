// cgh/units.h: quantities with units on the command line (spec §1, §10).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "holocast/cgh/error.h"
#include "holocast/cgh/units.h"

namespace holocast::cgh {
namespace {

// The message of the usage error that `parse` throws, or "" if it throws none.
template <typename Parse>
std::string usageMessage(Parse parse) {
  try {
    parse();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::Usage);
    EXPECT_EQ(error.exitStatus(), 2);
    return error.what();
  }
  return "";
}

std::string lengthError(const std::string& text) {
  return usageMessage([&] { parseLength(text, "--pitch"); });
}

std::string angleError(const std::string& text) {
  return usageMessage([&] { parseAngle(text, "--theta-step"); });
}

TEST(ParseLength, SiPrefixesGiveTheNearestDoubleToTheDecimalValue) {
  // Exactly the C++ literals: the prefix shifts the decimal exponent before conversion.
  EXPECT_EQ(parseLength("635nm", "--wavelength"), 635e-9);
  EXPECT_EQ(parseLength("8um", "--pitch"), 8e-6);
  EXPECT_EQ(parseLength("125mm", "--z"), 0.125);
  EXPECT_EQ(parseLength("0.1mm", "--z"), 1e-4);
  EXPECT_EQ(parseLength("2.5cm", "--z"), 0.025);
  EXPECT_EQ(parseLength("1e-3m", "--z"), 1e-3);
  EXPECT_EQ(parseLength("1E3nm", "--z"), 1e-6);
  EXPECT_EQ(parseLength("1.5km", "--z"), 1500.0);
  EXPECT_EQ(parseLength("3pm", "--z"), 3e-12);
  EXPECT_EQ(parseLength("405nm", "--wavelength"), 405e-9);
  EXPECT_EQ(parseLength("1550nm", "--wavelength"), 1550e-9);
}

TEST(ParseLength, AcceptsMicroSignAndGreekMu) {
  EXPECT_EQ(parseLength("8\xC2\xB5m", "--pitch"), 8e-6);  // U+00B5 MICRO SIGN
  EXPECT_EQ(parseLength("8\xCE\xBCm", "--pitch"), 8e-6);  // U+03BC GREEK SMALL LETTER MU
}

TEST(ParseLength, AcceptsSignsAndBarePoints) {
  EXPECT_EQ(parseLength("-2mm", "--x"), -0.002);  // range checks are the caller's
  EXPECT_EQ(parseLength("+5mm", "--x"), 0.005);
  EXPECT_EQ(parseLength(".5mm", "--x"), 0.0005);
  EXPECT_EQ(parseLength("5.mm", "--x"), 0.005);
  EXPECT_EQ(parseLength("0m", "--x"), 0.0);
  EXPECT_EQ(parseLength("0e-400m", "--x"), 0.0);  // an exact zero is not an underflow
}

TEST(ParseLength, RefusesABareNumberAndSuggestsAUnit) {
  EXPECT_EQ(lengthError("8").rfind("--pitch: '8' needs a unit, e.g. 8um", 0), 0u)
      << lengthError("8");
  EXPECT_NE(lengthError("1e-3").find("needs a unit"), std::string::npos);
  EXPECT_NE(lengthError("-4").find("needs a unit"), std::string::npos);
}

// Someone typing SI metres ("8e-6") must not be told "8e-6um", a million times smaller.
TEST(ParseLength, AScientificBareNumberIsHintedInSiUnits) {
  EXPECT_EQ(lengthError("8e-6").rfind("--pitch: '8e-6' needs a unit, e.g. 8e-6m, i.e. 8um (", 0), 0u)
      << lengthError("8e-6");
  EXPECT_EQ(lengthError("6.35e-7").find("e.g. 6.35e-7m, i.e. 635nm"), lengthError("6.35e-7").find("e.g."))
      << lengthError("6.35e-7");
  EXPECT_EQ(lengthError("8e-6").find("8e-6um"), std::string::npos) << lengthError("8e-6");
  EXPECT_NE(angleError("1.7e-4").find("e.g. 1.7e-4rad, i.e. 0.00974028deg"), std::string::npos)
      << angleError("1.7e-4");
}

TEST(ParseLength, RefusesUnknownUnitsAndTrailingJunk) {
  for (const char* text :
       {"8furlong", "8umx", "8um3", "8mm.", "8M", "8Mm", "8e", "8e+", "5em", "8m/s", "0x10m"}) {
    std::string message = lengthError(text);
    EXPECT_NE(message.find("unknown unit"), std::string::npos) << text << ": " << message;
    EXPECT_NE(message.find(std::string("'") + text + "'"), std::string::npos) << message;
  }
}

TEST(ParseLength, RefusesWhitespaceAndShowsTheJoinedForm) {
  std::string message = lengthError("2.5 mm");
  EXPECT_NE(message.find("whitespace"), std::string::npos) << message;
  EXPECT_NE(message.find("'2.5mm'"), std::string::npos) << message;
  for (const char* text : {" 8um", "8um ", "8\tum", "8m m"}) {
    EXPECT_NE(lengthError(text).find("whitespace"), std::string::npos) << text;
  }
}

TEST(ParseLength, RefusesEmptyAndNonNumbers) {
  EXPECT_NE(lengthError("").find("empty"), std::string::npos);
  for (const char* text : {"-", "+", ".", "mm", "-mm", "e5m", "abc", "--8um", "8..1mm"}) {
    EXPECT_NE(lengthError(text), "") << text;
  }
}

TEST(ParseLength, RefusesNanAndInfinityInAnySpelling) {
  for (const char* text : {"nan", "NaN", "nanm", "inf", "-inf", "+infmm", "Infinitym"}) {
    EXPECT_NE(lengthError(text).find("not a finite number"), std::string::npos) << text;
  }
}

TEST(ParseLength, RefusesOverflowAndUnderflow) {
  for (const char* text : {"1e400m", "1e308km", "1e99999999999999999999m", "1e-400m", "-1e400m"}) {
    EXPECT_NE(lengthError(text).find("out of range"), std::string::npos) << text;
  }
}

TEST(ParseLength, ErrorsAreOneLineEvenForControlCharacters) {
  std::string message = lengthError("8m\nm");
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find("\\x0a"), std::string::npos) << message;
  EXPECT_EQ(lengthError("8\x01m").find('\x01'), std::string::npos);
}

TEST(ParseAngle, DegreesMatchTheSettingsDefaultBitForBit) {
  EXPECT_EQ(parseAngle("0.01deg", "--theta-step"), 0.01 * 3.14159265358979323846 / 180.0);
  EXPECT_EQ(parseAngle("2\xC2\xB0", "--tilt"), 2 * std::numbers::pi / 180.0);
}

TEST(ParseAngle, AcceptsRadianPrefixesAndArcUnits) {
  EXPECT_EQ(parseAngle("1.5mrad", "--theta-step"), 1.5e-3);
  EXPECT_EQ(parseAngle("1rad", "--theta-step"), 1.0);
  EXPECT_EQ(parseAngle("3urad", "--theta-step"), 3e-6);
  EXPECT_EQ(parseAngle("3\xC2\xB5rad", "--theta-step"), 3e-6);
  EXPECT_NEAR(parseAngle("60arcmin", "--theta-step"), std::numbers::pi / 180.0, 1e-17);
  EXPECT_NEAR(parseAngle("3600arcsec", "--theta-step"), std::numbers::pi / 180.0, 1e-17);
  EXPECT_EQ(parseAngle("-0.5deg", "--tilt"), -0.5 * std::numbers::pi / 180.0);
}

TEST(ParseAngle, SaysWhenALengthWasGivenForAnAngle) {
  std::string message = angleError("0.01mm");
  EXPECT_EQ(message.rfind("--theta-step: '0.01mm' is a length, expected an angle", 0), 0u)
      << message;
  EXPECT_NE(lengthError("5deg").find("is an angle, expected a length"), std::string::npos);
}

TEST(ParseAngle, RefusesABareNumber) {
  EXPECT_EQ(angleError("0.01").rfind("--theta-step: '0.01' needs a unit, e.g. 0.01deg", 0), 0u)
      << angleError("0.01");
}

TEST(ParseDuration, AcceptsSecondsAndTheirMultiples) {
  EXPECT_EQ(parseDuration("1.5s", "--time"), 1.5);
  EXPECT_EQ(parseDuration("20ms", "--time"), 0.02);
  EXPECT_EQ(parseDuration("3us", "--time"), 3e-6);
  EXPECT_EQ(parseDuration("2min", "--time"), 120.0);
  EXPECT_EQ(parseDuration("-1s", "--time"), -1.0);
  EXPECT_NE(usageMessage([] { parseDuration("2", "--time"); }).find("needs a unit"),
            std::string::npos);
}

TEST(ParseSize, ReadsWidthByHeight) {
  int width = 0, height = 0;
  parseSize("1920x1080", "--size", width, height);
  EXPECT_EQ(width, 1920);
  EXPECT_EQ(height, 1080);
  parseSize("1x1", "--size", width, height);
  EXPECT_EQ(width, 1);
  EXPECT_EQ(height, 1);
  parseSize("65536X65536", "--size", width, height);
  EXPECT_EQ(width, 65536);
  EXPECT_EQ(height, 65536);
}

TEST(ParseSize, RefusesZeroNegativeOversizedAndMalformedSizes) {
  for (const char* text :
       {"", "0x1080", "1920x0", "-1920x1080", "1920x-1080", "+1920x1080", "1920x1080x3", "1920",
        "x1080", "1920x", "1920 x 1080", "65537x1", "1x65537", "99999999999999999999x1", "1e3x5",
        "19a0x1080", "1920,1080", "1920x1080 ", "0x0"}) {
    int width = -7, height = -7;
    std::string message = usageMessage([&] { parseSize(text, "--size", width, height); });
    EXPECT_EQ(message.rfind("--size: ", 0), 0u) << "'" << text << "' gave '" << message << "'";
    EXPECT_EQ(width, -7) << text;  // outputs untouched on failure
    EXPECT_EQ(height, -7) << text;
  }
  EXPECT_NE(usageMessage([] {
              int w, h;
              parseSize("0x1080", "--size", w, h);
            }).find("1 to 65536"),
            std::string::npos);
}

TEST(ParseIntPair, ReadsTwoSignedIntegers) {
  int a = 0, b = 0;
  parseIntPair("3,4", "--offset", a, b);
  EXPECT_EQ(a, 3);
  EXPECT_EQ(b, 4);
  parseIntPair("-1,0", "--offset", a, b);
  EXPECT_EQ(a, -1);
  EXPECT_EQ(b, 0);
}

TEST(ParseIntPair, RefusesMalformedPairs) {
  for (const char* text : {"", "3", "3,", ",4", "3;4", "3,4,5", "a,b", "3 ,4", "3, 4",
                           "99999999999,1", "1.5,2", "--1,2"}) {
    int a = -7, b = -7;
    std::string message = usageMessage([&] { parseIntPair(text, "--offset", a, b); });
    EXPECT_EQ(message.rfind("--offset: ", 0), 0u) << "'" << text << "' gave '" << message << "'";
    EXPECT_EQ(a, -7) << text;
  }
}

TEST(FormatLength, PicksTheLargestUnitBelowTheValue) {
  EXPECT_EQ(formatLength(8e-6), "8 um");
  EXPECT_EQ(formatLength(635e-9), "635 nm");
  EXPECT_EQ(formatLength(0.125), "125 mm");
  EXPECT_EQ(formatLength(2.0), "2 m");
  EXPECT_EQ(formatLength(1500.0), "1.5 km");
  EXPECT_EQ(formatLength(3e-12), "3 pm");
  EXPECT_EQ(formatLength(-0.002), "-2 mm");
  EXPECT_EQ(formatLength(0.0), "0 m");
}

TEST(FormatLength, OutputParsesBackOnceTheSpaceIsRemoved) {
  for (double metres : {8e-6, 635e-9, 0.125, 2.0, 1500.0, 3e-12, -0.002}) {
    std::string text = formatLength(metres);
    text.erase(text.find(' '), 1);
    EXPECT_NEAR(parseLength(text, "--x"), metres, std::abs(metres) * 1e-6) << text;
  }
}

TEST(FormatAngle, WritesDegrees) {
  EXPECT_EQ(formatAngle(0.01 * std::numbers::pi / 180.0), "0.01 deg");
  // The paper's HEO 1080P fan: asin(635 nm / 16 um) = 2.27452 deg.
  EXPECT_EQ(formatAngle(std::asin(635e-9 / (2 * 8e-6))), "2.27452 deg");
  EXPECT_EQ(formatAngle(0.0), "0 deg");
}

TEST(FormatCount, WritesThreeDigitsWithAnSiPrefix) {
  EXPECT_EQ(formatCount(4.39e9), "4.39 G");
  EXPECT_EQ(formatCount(1.57e8, "rays/s"), "157 Mrays/s");
  EXPECT_EQ(formatCount(12500), "12.5 k");
  EXPECT_EQ(formatCount(230), "230");
  EXPECT_EQ(formatCount(230, "rays/s"), "230 rays/s");
  EXPECT_EQ(formatCount(0), "0");
  // Three digits that round up take the next prefix.
  EXPECT_EQ(formatCount(999882752, "B"), "1 GB");
  EXPECT_EQ(formatCount(999.7), "1 k");
}

}  // namespace
}  // namespace holocast::cgh
