// Parsing of physical quantities on the command line (spec §1): a number with a unit suffix.
// Lengths: km, m, cm, mm, um (or µm), nm, pm. Angles: rad, mrad, urad (or µrad), deg (or °),
// arcmin, arcsec. Durations: s, ms, us (or µs), ns, min, h. Units are case-sensitive; µ may be
// the micro sign U+00B5 or the Greek mu U+03BC.
// A bare number is refused, so that `--theta-step 0.01` cannot silently mean radians.
// Errors throw holocast::Error(Usage) naming the option and the text, in one line:
//   --pitch: '8' needs a unit, e.g. 8um (km, m, cm, mm, um, nm, pm)
//
// Number syntax: [+|-] digits [. digits] [e [+|-] digits], the unit glued to it. Refused:
// whitespace anywhere ("2.5 mm": the message suggests "2.5mm"), empty text, nan, inf, hex,
// unknown units or trailing junk ("8um3"), and values that overflow or underflow a double.
// Negative values parse; range checks are the caller's. A prefix shifts the decimal exponent
// before the one rounding, so parseLength("635nm") == 635e-9 exactly.
//
// parseSize: "WxH" (or "WXH"), decimal digits only, each side 1 .. 65536.
// parseIntPair: "A,B", optional sign on each, no spaces, within int.
// On any error the output arguments are left unchanged. Thread-safe (no shared state).
#pragma once

#include <string>
#include <string_view>

namespace holocast::cgh {

double parseLength(const std::string& text, const std::string& option);  // metres
double parseAngle(const std::string& text, const std::string& option);   // radians
double parseDuration(const std::string& text, const std::string& option);  // seconds: s, ms, us, min
void parseSize(const std::string& text, const std::string& option, int& width, int& height);  // "WxH"
void parseIntPair(const std::string& text, const std::string& option, int& a, int& b);       // "A,B"

// Human-readable SI formatting for messages and tables: formatLength(8e-6) == "8 um".
std::string formatLength(double metres);
std::string formatAngle(double radians);  // in degrees: "0.01 deg"
// A count with an SI prefix, 3 significant digits: "4.39 G", "157 M", "12.5 k", "230"; with a
// unit, "157 Mrays/s" or "230 rays/s".
std::string formatCount(double count, std::string_view unit = {});

}  // namespace holocast::cgh
