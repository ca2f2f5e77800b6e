// spec §1: physical quantities on the command line are a number glued to a unit ("635nm").
//
// Grammar, on purpose narrower than strtod: [+|-] digits [. digits] [(e|E) [+|-] digits] unit,
// with no whitespace anywhere (so "2.5 mm" is refused with a hint, rather than half the
// shell's quoting rules deciding what it means), no hex, no "inf" or "nan".
// SI prefixes are applied by shifting the decimal exponent before the one conversion, so
// "635nm" is exactly the double nearest 635e-9 (the same as the C++ literal), not 635 · 1e-9
// rounded twice.
#include "holocast/cgh/units.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>
#include <string_view>
#include <system_error>

#include "holocast/cgh/error.h"

namespace holocast::cgh {
namespace {

// How a unit turns its number into SI: a shift of the decimal exponent (exact), then a factor.
struct Unit {
  std::string_view name;
  int exponentShift;
  double numerator = 1;    // value · numerator / denominator, in that order, so that "0.01deg"
  double denominator = 1;  // equals 0.01 * pi / 180.0 as HologramSettings writes it
};

constexpr double kPi = std::numbers::pi;

constexpr std::array kLengthUnits{
    Unit{"km", 3},         Unit{"m", 0},    Unit{"cm", -2},
    Unit{"mm", -3},        Unit{"um", -6},  Unit{"\xC2\xB5m", -6},  // micro sign
    Unit{"\xCE\xBCm", -6},  // Greek small mu, what many keyboards produce
    Unit{"nm", -9},        Unit{"pm", -12},
};
constexpr std::array kAngleUnits{
    Unit{"rad", 0},
    Unit{"mrad", -3},
    Unit{"urad", -6},
    Unit{"\xC2\xB5rad", -6},
    Unit{"\xCE\xBCrad", -6},
    Unit{"deg", 0, kPi, 180.0},
    Unit{"\xC2\xB0", 0, kPi, 180.0},  // degree sign
    Unit{"arcmin", 0, kPi, 10800.0},
    Unit{"arcsec", 0, kPi, 648000.0},
};
constexpr std::array kDurationUnits{
    Unit{"s", 0},
    Unit{"ms", -3},
    Unit{"us", -6},
    Unit{"\xC2\xB5s", -6},
    Unit{"\xCE\xBCs", -6},
    Unit{"ns", -9},
    Unit{"min", 0, 60.0, 1.0},
    Unit{"h", 0, 3600.0, 1.0},
};

struct Quantity {
  const char* noun;         // "a length"
  const char* exampleUnit;  // used in "e.g. 8um"
  const char* siUnit;       // what a number with an exponent most likely means: "8e-6" → "8e-6m"
  const char* unitList;     // for messages
  std::span<const Unit> units;
};

const Quantity kLength{"a length", "um", "m", "km, m, cm, mm, um, nm, pm", kLengthUnits};
const Quantity kAngle{"an angle", "deg", "rad", "rad, mrad, urad, deg, arcmin, arcsec", kAngleUnits};
const Quantity kDuration{"a duration", "s", "s", "s, ms, us, ns, min, h", kDurationUnits};

// A bare number written in scientific notation ("8e-6") is most likely SI (metres, radians,
// seconds): the hint gives it that unit and, for a length, the same value in the unit that
// reads best ("8e-6m, i.e. 8um"), never the example unit glued to it ("8e-6um" would be a
// million times smaller than what was meant).
std::string siHint(const Quantity& q, std::string_view text) {
  std::string hint = std::string(text) + q.siUnit;
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value) || value == 0)
    return hint;
  if (&q == &kLength) {
    for (const Unit& u : kLengthUnits) {
      if (u.name.front() < 0) continue;  // the ASCII names only (not µm, μm)
      const double scaled = value / std::pow(10.0, u.exponentShift);
      if (std::abs(scaled) >= 1.0 && std::abs(scaled) < 1000.0) {
        char buffer[64];
        std::snprintf(buffer, sizeof buffer, "%.6g%.*s", scaled, int(u.name.size()), u.name.data());
        if (u.name != q.siUnit) hint += std::string(", i.e. ") + buffer;
        break;
      }
    }
  } else if (&q == &kAngle) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, ", i.e. %.6gdeg", value * 180.0 / kPi);
    hint += buffer;
  }
  return hint;
}

// The user's text, quoted for a one-line message: control bytes become \xNN.
std::string quoted(std::string_view text) {
  std::string out = "'";
  for (char c : text) {
    auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "'";
}

[[noreturn]] void fail(const std::string& option, const std::string& message) {
  throwUsage(option + ": " + message);
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

const Unit* findUnit(const Quantity& quantity, std::string_view name) {
  for (const Unit& unit : quantity.units) {
    if (unit.name == name) return &unit;
  }
  return nullptr;
}

// The number's parts as written: mantissa text (sign, digits, point) and its decimal exponent.
struct Decimal {
  std::string_view mantissa;
  long long exponent = 0;
  std::string_view unit;  // everything after the number
  bool hasDigits = false;
  bool exponentOverflow = false;
};

Decimal scanDecimal(std::string_view text) {
  Decimal result;
  size_t pos = 0;
  if (pos < text.size() && (text[pos] == '+' || text[pos] == '-')) ++pos;
  size_t digits = 0;
  while (pos < text.size() && isDigit(text[pos])) ++pos, ++digits;
  if (pos < text.size() && text[pos] == '.') {
    ++pos;
    while (pos < text.size() && isDigit(text[pos])) ++pos, ++digits;
  }
  result.hasDigits = digits > 0;
  result.mantissa = text.substr(0, pos);
  // An exponent only when 'e' is followed by digits: "5em" is 5 with the unit "em".
  if (result.hasDigits && pos < text.size() && (text[pos] == 'e' || text[pos] == 'E')) {
    size_t expPos = pos + 1;
    if (expPos < text.size() && (text[expPos] == '+' || text[expPos] == '-')) ++expPos;
    size_t expDigitsStart = expPos;
    while (expPos < text.size() && isDigit(text[expPos])) ++expPos;
    if (expPos > expDigitsStart) {
      std::string_view expText = text.substr(pos + 1, expPos - pos - 1);
      if (expText.front() == '+') expText.remove_prefix(1);
      auto [end, ec] =
          std::from_chars(expText.data(), expText.data() + expText.size(), result.exponent);
      // Exponents beyond any double are "out of range", however many digits they have.
      if (ec != std::errc() || result.exponent > 100000 || result.exponent < -100000) {
        result.exponentOverflow = true;
      }
      (void)end;
      pos = expPos;
    }
  }
  result.unit = text.substr(pos);
  return result;
}

bool startsWithNonFinite(std::string_view text) {
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) text.remove_prefix(1);
  auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; };
  auto starts = [&](std::string_view word) {
    if (text.size() < word.size()) return false;
    for (size_t i = 0; i < word.size(); ++i) {
      if (lower(text[i]) != word[i]) return false;
    }
    return true;
  };
  return starts("nan") || starts("inf");
}

double parseQuantity(const std::string& text, const std::string& option, const Quantity& quantity) {
  const std::string example = std::string("8") + quantity.exampleUnit;
  if (text.empty()) {
    fail(option, "empty value, expected " + std::string(quantity.noun) + " such as " + example);
  }
  for (char c : text) {
    if (isSpace(c)) {
      std::string joined;
      for (char k : text) {
        if (!isSpace(k)) joined += k;
      }
      fail(option, quoted(text) + " contains whitespace; write the number and unit together" +
                       (joined.empty() ? std::string() : ", e.g. " + quoted(joined)));
    }
  }
  if (startsWithNonFinite(text)) {
    fail(option, quoted(text) + " is not a finite number");
  }
  Decimal decimal = scanDecimal(text);
  if (!decimal.hasDigits) {
    fail(option, quoted(text) + " is not a number with a unit, e.g. " + example);
  }
  if (decimal.unit.empty()) {
    const bool scientific = decimal.exponent != 0 || decimal.exponentOverflow;
    const std::string hint = scientific ? siHint(quantity, text)
                                        : std::string(decimal.mantissa) + quantity.exampleUnit;
    fail(option, quoted(text) + " needs a unit, e.g. " + hint + " (" + quantity.unitList + ")");
  }
  const Unit* unit = findUnit(quantity, decimal.unit);
  if (unit == nullptr) {
    for (const Quantity* other : {&kLength, &kAngle, &kDuration}) {
      if (other != &quantity && findUnit(*other, decimal.unit) != nullptr) {
        fail(option, quoted(text) + " is " + other->noun + ", expected " + quantity.noun + " (" +
                         quantity.unitList + ")");
      }
    }
    fail(option, "unknown unit " + quoted(decimal.unit) + " in " + quoted(text) + ", expected " +
                     quantity.noun + " (" + quantity.unitList + ")");
  }
  if (decimal.exponentOverflow) fail(option, quoted(text) + " is out of range");

  // from_chars takes no leading '+'.
  std::string_view mantissa = decimal.mantissa;
  if (mantissa.front() == '+') mantissa.remove_prefix(1);
  std::string shifted(mantissa);
  shifted += 'e';
  shifted += std::to_string(decimal.exponent + unit->exponentShift);
  double value = 0;
  auto [end, ec] = std::from_chars(shifted.data(), shifted.data() + shifted.size(), value);
  if (ec == std::errc::result_out_of_range) {
    // Overflow, or an underflow that would silently read as zero: both refused.
    fail(option, quoted(text) + " is out of range");
  }
  if (ec != std::errc() || end != shifted.data() + shifted.size()) {
    fail(option, quoted(text) + " is not a number with a unit, e.g. " + example);
  }
  value = value * unit->numerator / unit->denominator;
  if (!std::isfinite(value)) fail(option, quoted(text) + " is out of range");
  return value;
}

// A decimal integer with no sign, no whitespace, at most `limit`.
bool parseUnsigned(std::string_view text, long long limit, long long& value) {
  if (text.empty() || text.size() > 18) return false;
  for (char c : text) {
    if (!isDigit(c)) return false;
  }
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size() && value <= limit;
}

bool parseSigned(std::string_view text, int& value) {
  std::string_view digits = text;
  if (!digits.empty() && (digits.front() == '-' || digits.front() == '+')) digits.remove_prefix(1);
  if (digits.empty()) return false;
  for (char c : digits) {
    if (!isDigit(c)) return false;
  }
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string formatScaled(double value, double unitSize, const char* unitName) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g %s", value / unitSize, unitName);
  return buffer;
}

}  // namespace

double parseLength(const std::string& text, const std::string& option) {
  return parseQuantity(text, option, kLength);
}

double parseAngle(const std::string& text, const std::string& option) {
  return parseQuantity(text, option, kAngle);
}

double parseDuration(const std::string& text, const std::string& option) {
  return parseQuantity(text, option, kDuration);
}

void parseSize(const std::string& text, const std::string& option, int& width, int& height) {
  constexpr long long kMaxSide = 65536;
  const std::string expected = ", expected WIDTHxHEIGHT such as 1920x1080";
  size_t cross = text.find_first_of("xX");
  if (text.empty()) fail(option, "empty value" + expected);
  if (cross == std::string::npos) fail(option, quoted(text) + " is not a size" + expected);
  long long parsedWidth = 0, parsedHeight = 0;
  std::string_view view(text);
  std::string_view widthText = view.substr(0, cross), heightText = view.substr(cross + 1);
  // Digits only: a sign, a space or a second 'x' is malformed. Long digit strings are parsed
  // against a generous limit so that "99999999999999999999x1" reads as too large, not as junk.
  auto side = [&](std::string_view sideText, long long& value) {
    if (parseUnsigned(sideText, std::numeric_limits<long long>::max(), value)) return true;
    bool allDigits = !sideText.empty();
    for (char c : sideText) allDigits = allDigits && isDigit(c);
    if (allDigits) {
      value = kMaxSide + 1;  // longer than 18 digits
      return true;
    }
    return false;
  };
  if (!side(widthText, parsedWidth) || !side(heightText, parsedHeight)) {
    fail(option, quoted(text) + " is not a size" + expected);
  }
  if (parsedWidth < 1 || parsedHeight < 1 || parsedWidth > kMaxSide || parsedHeight > kMaxSide) {
    fail(option, quoted(text) + ": width and height must be 1 to 65536 samples");
  }
  width = static_cast<int>(parsedWidth);
  height = static_cast<int>(parsedHeight);
}

void parseIntPair(const std::string& text, const std::string& option, int& a, int& b) {
  const std::string expected = ", expected two integers A,B such as 3,4";
  if (text.empty()) fail(option, "empty value" + expected);
  size_t comma = text.find(',');
  if (comma == std::string::npos) fail(option, quoted(text) + " is not a pair" + expected);
  std::string_view view(text);
  int first = 0, second = 0;
  if (!parseSigned(view.substr(0, comma), first) || !parseSigned(view.substr(comma + 1), second)) {
    fail(option, quoted(text) + " is not a pair of integers" + expected);
  }
  a = first;
  b = second;
}

std::string formatLength(double metres) {
  double magnitude = std::fabs(metres);
  if (!std::isfinite(metres) || magnitude == 0) return formatScaled(metres, 1, "m");
  if (magnitude >= 1e3) return formatScaled(metres, 1e3, "km");
  if (magnitude >= 1) return formatScaled(metres, 1, "m");
  if (magnitude >= 1e-3) return formatScaled(metres, 1e-3, "mm");
  if (magnitude >= 1e-6) return formatScaled(metres, 1e-6, "um");
  if (magnitude >= 1e-9) return formatScaled(metres, 1e-9, "nm");
  return formatScaled(metres, 1e-12, "pm");
}

std::string formatCount(double v, std::string_view unit) {
  char buf[48];
  // The thresholds are where 3 digits round up to the next prefix (999.9 k is "1 M", not "1e+03 k").
  const char* prefix = v >= 999.5e6 ? "G" : v >= 999.5e3 ? "M" : v >= 999.5 ? "k" : "";
  const double scaled = v >= 999.5e6 ? v / 1e9 : v >= 999.5e3 ? v / 1e6 : v >= 999.5 ? v / 1e3 : v;
  if (*prefix) std::snprintf(buf, sizeof buf, "%.3g %s", scaled, prefix);
  else std::snprintf(buf, sizeof buf, unit.empty() ? "%.0f" : "%.0f ", scaled);
  return std::string(buf) + std::string(unit);
}

std::string formatAngle(double radians) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g deg", radians * 180.0 / kPi);
  return buffer;
}

}  // namespace holocast::cgh
