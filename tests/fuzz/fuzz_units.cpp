// The command line's value parsers: lengths, angles and durations with their units, WxH sizes
// and A,B pairs (cgh/units.h), --blaze and --lens (cgh/slm_encoding.h), --packing
// (cgh/slm_profile.h) and --animation (anim/animation_selection.h). The input is one option's
// text, given to every parser in turn. Each refuses with Error(Usage) and, for the sizes and
// pairs, leaves its outputs unchanged; what it accepts is finite and in its documented range.
#include <climits>
#include <cmath>
#include <cstdint>
#include <string>

#include "holocast/anim/animation_selection.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/cgh/slm_profile.h"
#include "holocast/cgh/units.h"
#include "tests/fuzz/fuzz_support.h"

using namespace holocast;
using fuzz::require;

namespace {

constexpr fuzz::Kinds kUsage = {ErrorKind::Usage};

template <class F>
void quantity(F parse, const std::string& text) {
  double value = 0;
  if (fuzz::attempt([&] { value = parse(text, "--fuzz"); }, kUsage)) {
    require(std::isfinite(value), "a quantity that is not finite");
    // Formatting what was parsed must not fail either.
    (void)cgh::formatLength(value);
    (void)cgh::formatAngle(value);
    (void)cgh::formatCount(std::abs(value), "rays/s");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  quantity(cgh::parseLength, text);
  quantity(cgh::parseAngle, text);
  quantity(cgh::parseDuration, text);

  int width = -7, height = -7;
  if (fuzz::attempt([&] { cgh::parseSize(text, "--size", width, height); }, kUsage))
    require(width >= 1 && width <= 65536 && height >= 1 && height <= 65536,
            "a size outside 1 .. 65536");
  else
    require(width == -7 && height == -7, "parseSize changed its outputs on an error");
  int a = INT_MIN, b = INT_MAX;
  if (!fuzz::attempt([&] { cgh::parseIntPair(text, "--offset", a, b); }, kUsage))
    require(a == INT_MIN && b == INT_MAX, "parseIntPair changed its outputs on an error");

  // With the wavelength and the pitch of a typical SLM, and without (angles are then refused).
  for (double wavelength : {633e-9, 0.0}) {
    cgh::Blaze blaze;
    if (fuzz::attempt([&] { blaze = cgh::parseBlaze(text, wavelength, 8e-6, "--blaze"); }, kUsage))
      require(std::abs(blaze.cyclesPerPixelX) <= 0.5 && std::abs(blaze.cyclesPerPixelY) <= 0.5,
              "a blaze beyond 0.5 cycles per pixel (or not finite)");
  }
  double focal = 0;
  if (fuzz::attempt([&] { focal = cgh::parseLensFocal(text, "--lens"); }, kUsage))
    require(std::isfinite(focal) && focal != 0, "a lens focal length that is 0 or not finite");

  cgh::Packing packing;
  if (fuzz::attempt([&] { packing = cgh::parsePacking(text, "--packing"); }, kUsage))
    require(cgh::parsePacking(cgh::packingName(packing), "--packing") == packing,
            "packingName does not read back");

  anim::AnimationSelection selection;
  if (fuzz::attempt([&] { selection = anim::AnimationSelection::parse(text); }, kUsage)) {
    if (selection.kind == anim::AnimationSelection::Kind::Index)
      require(selection.index >= 0, "a negative animation index");
    // Against a scene without animations: a default or "all" selects none, the rest refuse.
    fuzz::attempt([&] { anim::selectAnimations(cgh::Scene{}, selection); }, kUsage);
  }
  return 0;
}
