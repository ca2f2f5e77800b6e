// Phase LUTs (cgh/calibration.h): the input is the file's text, read as each format in turn
// (.csv, .json, and the plain text of .lut/.blt/.txt, one parser for the three). An accepted
// LUT has 2 .. 65536 entries and answers levelFor over [0, 1).
#include <cmath>
#include <cstdint>
#include <string_view>

#include "holocast/cgh/calibration.h"
#include "tests/fuzz/fuzz_support.h"

using namespace holocast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const char* extension : {".csv", ".json", ".txt"}) {
    cgh::PhaseLut lut;
    if (!fuzz::attempt([&] { lut = cgh::parsePhaseLut(text, extension, "fuzz.lut"); })) continue;
    fuzz::require(lut.levels.size() >= 2 && lut.levels.size() <= 65536,
                  "a LUT of fewer than 2 or more than 65536 entries");
    fuzz::require(std::isfinite(lut.wavelengthMetres) && lut.wavelengthMetres >= 0,
                  "a LUT's wavelength is not finite");
    uint16_t highest = lut.maxLevel();
    for (double cycles : {0.0, 0.25, 0.5, 0.999999999, std::nextafter(1.0, 0.0)})
      fuzz::require(lut.levelFor(cycles) <= highest, "levelFor is above maxLevel");
  }
  return 0;
}
