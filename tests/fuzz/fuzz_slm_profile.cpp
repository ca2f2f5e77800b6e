// SLM profile JSON (cgh/slm_profile.h): the input is the profile's text. An accepted profile
// must hold every range the header gives, the PLM layout's included.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "holocast/cgh/slm_profile.h"
#include "tests/fuzz/fuzz_support.h"

using namespace holocast;
using fuzz::require;

namespace {

bool positive(double v) { return std::isfinite(v) && v > 0; }

void checkPlm(const cgh::PlmLayout& plm, int phaseLevels) {
  const size_t n = plm.displacementRatios.size();
  require(n >= 2 && n <= 256 && plm.memoryLut.size() == n && plm.states() == phaseLevels,
          "the PLM's states are not one per ratio and phase level");
  require(plm.displacementRatios.front() == 0 && plm.displacementRatios.back() == 1,
          "the PLM's ratios do not run from 0 to 1");
  for (size_t k = 1; k < n; ++k)
    require(plm.displacementRatios[k - 1] < plm.displacementRatios[k],
            "the PLM's ratios do not strictly increase");
  require(plm.rows >= 1 && plm.rows <= 4 && plm.cols >= 1 && plm.cols <= 4 &&
              plm.rows * plm.cols <= 8 && plm.electrodeBit.size() == size_t(plm.rows * plm.cols),
          "the PLM's electrode layout");
  for (uint8_t bit : plm.electrodeBit) require(bit < plm.rows * plm.cols, "an electrode bit");
  for (uint8_t v : plm.memoryLut)
    require(v < (1u << (plm.rows * plm.cols)), "a memory value does not fit the cells");
  for (double phase : plm.statePhases()) require(std::isfinite(phase), "a state's phase");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  cgh::SlmProfile p;
  if (!fuzz::attempt([&] { p = cgh::parseSlmProfile(text, "fuzz.json"); })) return 0;
  require(!p.name.empty() && !p.source.empty(), "an empty name or source");
  require(p.width >= 1 && p.width <= 65536 && p.height >= 1 && p.height <= 65536,
          "the resolution is out of range");
  require(positive(p.pitchMetres) && positive(p.refreshHz) && positive(p.phaseStrokeRadians) &&
              positive(p.phaseStrokeWavelengthMetres),
          "a quantity is not finite and positive");
  require(p.bitDepth >= 1 && p.bitDepth <= 16, "bit_depth is out of range");
  require(p.phaseLevels >= 2 && p.phaseLevels <= 65536 && p.phaseLevels <= p.packing.capacity(),
          "phase_levels is out of range of the packing");
  require(positive(p.wavelengthMinMetres) && p.wavelengthMinMetres <= p.wavelengthMaxMetres &&
              std::isfinite(p.wavelengthMaxMetres),
          "the wavelength range");
  require(!p.fillFactor || (*p.fillFactor > 0 && *p.fillFactor <= 1), "the fill factor");
  require(p.hasDisplay || p.usbVendorId, "neither display nor usb");
  require(p.usbVendorId.has_value() == p.usbProductId.has_value(), "half a USB id");
  if (p.packing.kind == cgh::PackingKind::Plm)
    checkPlm(p.packing.plm, p.phaseLevels);
  else
    require(p.packing.plm.empty(), "a PLM layout without packing plm");
  // The packing's name reads back as the same packing (without the profile's PLM layout).
  cgh::Packing again = cgh::parsePacking(cgh::packingName(p.packing), "--packing");
  again.plm = p.packing.plm;
  require(again == p.packing, "packingName does not read back");
  return 0;
}
