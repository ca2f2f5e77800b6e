// The SLM encoding, the CPU reference of gpu/slm_encode_pass.h: a complex
// field in, the bytes of the frame the device takes out. Per sample (i, j) (spec §1 frame: column
// i, row j, row 0 at the top, x = i − (W−1)/2 and y = (H−1)/2 − j in pixels):
//
//   phase  u = wrap(arg H / 2π + correction(i, j) + blaze + lens)          in cycles, [0, 1)
//   blaze  = fx·x + fy·y      cycles; fx, fy in cycles per pixel (|f| <= 1/2); +fx tilts the
//            wave toward +x, by the grating equation sin θx = λ·fx / p (blazeFromAngles)
//   lens   = −r² / (2 λ F)    cycles (the phase −π r²/(λF)), r² = p²·(x² + y²) in metres²; F > 0
//            focuses the light at z = +F (toward the viewer, spec §1/§4 with waves exp(+ikr))
//   index  = floor(N·u + ½) mod N, N = the LUT's size, or phaseLevels without a LUT
//   level  = lut.levels[index], or index without a LUT
// Carrier arithmetic: the carrier (blaze + lens) is formed in double from x, y (exact: integers
// or half-integers), the host's coefficient fx, fy and a = p²/(2λF), in this order:
// c = fx·x + fy·y − a·(x·x + y·y), then reduced to c − floor(c) before anything else is added,
// so nothing is lost at large x (|c| stays below 2^53 ulps of its integer part). The GPU does the
// same operations in the same order in double (add, mul and floor are exact or correctly
// rounded there too), so the carrier agrees bit for bit.
// Without carrier and correction and with N = 256 (plainKinoform()), the index is spec §7's
// kinoform level exactly: round(256·wrap(arg H)/2π) mod 256 with H = 0 (or a non-finite
// component) -> 0, bit for bit cgh::encodeKinoform (and gpu::KinoformEncoder).
// Otherwise H = 0 or non-finite has arg 0 (it still gets the carrier), and arg H is atan2 in
// double (the GPU's is a double atan of its own, within ~1e-15 rad: see slm_encode_pass.h).
//
// Packing into the frame (row-major, row 0 at the top; `channels` bytes a pixel, RGB order):
//   gray8       1 channel: byte = level (levels < 256)
//   rgb10       3 channels: R = level >> 2 (bits 9..2), G = 0, B = level & 3 (bits 1..0 in B's
//               bits 1..0): 10 bits over an 8-bit link, 8 in red and 2 in blue, as the issue
//               describes Meadowlark's HDMI SLMs. Meadowlark's own HDMI SDK header says
//               otherwise for the 1920x1152 (it reads 8 bits from the red channel only: its
//               profile is gray8), and the layout of the 10-bit mode of its 1920x1200 was not
//               found; check a device's manual before using rgb10 with it.
//   rg16        3 channels: R = level >> 8, G = level & 255, B = 0
//   bitplane:B  3 channels, 24 bitplanes per frame carry 24/B holograms ("slots"): bit b of the
//               level of slot k is bitplane p = k·B + b, and planes 0..7 are G bits 0..7, 8..15
//               R bits 0..7, 16..23 B bits 0..7 — the DLPC900's video-pattern order (pattern 0 =
//               G0, ..., 8 = R0, ..., 16 = B0; for B-bit patterns, pattern k = planes k·B ..
//               k·B+B−1). Packing a slot rewrites only that slot's bits of the frame.
//   plm         3 channels, a TI phase light modulator (PlmLayout in cgh/slm_profile.h): the
//               level is the phase state k; the frame is the memory-cell image, (cols·W) ×
//               (rows·H) pixels, and each of its 24 bitplanes (the bitplane order above) is one
//               binary hologram: slot s sets bitplane s of frame pixel (X, Y) to bit
//               electrodeBit[r·cols + c] of memoryLut[k], where pixel (i, j) has state k,
//               X = cols·i + c and Y = rows·j + r, X → cols·W − 1 − X when flipCols and
//               Y → rows·H − 1 − Y when flipRows (TI ti_plm's electrode_map). The profile's LUT
//               (encodingForProfile) quantises to the nearest state phase.
//
// Errors: validate() refuses an inconsistent encoding with Error(Usage) in one line (levels the
// packing cannot carry, a LUT level beyond it, a correction of another size, |f| > 1/2, a lens
// without wavelength/pitch, ...); sizes that do not match the spans are Error(Internal).
// Ownership: SlmEncoding is a plain value (it holds the LUT and the correction). Thread safety:
// the functions are pure.
#pragma once

#include <complex>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "holocast/cgh/calibration.h"
#include "holocast/cgh/slm_profile.h"

namespace holocast::cgh {

struct Blaze {
  double cyclesPerPixelX = 0, cyclesPerPixelY = 0;
  bool operator==(const Blaze&) const = default;
};

// f = p·sin θ / λ for each axis (the grating equation); angles in radians, |θ| < π/2.
Blaze blazeFromAngles(double angleX, double angleY, double wavelengthMetres, double pitchMetres);
// θ = asin(λ·f / p): the first order's angle for f cycles per pixel.
double blazeAngle(double cyclesPerPixel, double wavelengthMetres, double pitchMetres);

// The --blaze value: "FX,FY" or "FX", each a bare number in cycles per pixel (0.125) or an
// angle with its unit (cgh/units.h: "0.5deg", "2mrad"), mixed freely: "0.1,0.5deg".
// Angles need wavelength and pitch (> 0). Error(Usage) naming `option` otherwise.
Blaze parseBlaze(const std::string& text, double wavelengthMetres, double pitchMetres,
                 const std::string& option);
// The --lens value: a length with its unit ("250mm", "-1m"), finite and nonzero.
double parseLensFocal(const std::string& text, const std::string& option);

struct SlmEncoding {
  int width = 0, height = 0;
  double pitchMetres = 0, wavelengthMetres = 0;  // needed by the lens (and angle blazes)
  int phaseLevels = 256;                         // L without a LUT
  Packing packing;
  Blaze blaze;
  double lensFocalMetres = 0;  // 0: no lens
  PhaseLut lut;                // empty: the uniform rule
  CorrectionMap correction;    // empty: none

  void validate() const;  // see Errors above
  bool hasCarrier() const;
  int indexCount() const { return lut.empty() ? phaseLevels : int(lut.levels.size()); }
  bool plainKinoform() const;      // no carrier, no correction, N = 256: the exact spec §7 path
  double lensCoefficient() const;  // a = p²/(2λF) in cycles per pixel², 0 without a lens
  // The frame the device takes: width × height pixels, or the PLM's memory-cell image.
  int frameWidth() const { return width * packing.cellsX(); }
  int frameHeight() const { return height * packing.cellsY(); }
  size_t frameBytes() const {
    return size_t(frameWidth()) * size_t(frameHeight()) * size_t(packing.channels());
  }
};

// Size, pitch, levels and packing from the profile; the wavelength as given (metres, > 0). A PLM
// profile also sets the LUT: lutFromLevelPhases of its state phases (PlmLayout::statePhases),
// 65536 entries (the most a LUT has), so that each phase takes the state whose phase is nearest
// (to 2π/131072: TI ti_plm's quantize, up to that resolution at a bucket edge).
SlmEncoding encodingForProfile(const SlmProfile& profile, double wavelengthMetres);

// The carrier blaze + lens of pixel (i, j) in cycles, reduced into [0, 1) (see above).
double carrierCycles(const SlmEncoding& encoding, int i, int j);

// The device level of every sample (width·height, row-major). field.size() and levels.size()
// must be width·height.
void encodeLevels(const SlmEncoding& encoding, std::span<const std::complex<float>> field,
                  std::span<uint16_t> levels);
std::vector<uint16_t> encodeLevels(const SlmEncoding& encoding,
                                   std::span<const std::complex<float>> field);

// The slot that stands for every slot of a bitplane or plm frame: the hologram fills all its
// bitplanes (TI ti_plm's replicate_bits), so a controller that shows them in turn shows it all
// the frame time.
constexpr int kAllSlots = -1;

// Packs levels (one per pixel, `width` a row) into `frame` (its pixels·channels bytes: for plm
// the memory-cell image); for bitplane and plm packings only slot `slot`'s bits change (0 <= slot
// < packing.slots(), or kAllSlots), for the others the whole frame.
void packLevels(const Packing& packing, std::span<const uint16_t> levels, int width, int slot,
                std::span<uint8_t> frame);
// The same for packings whose frame pixels are the levels' (all but plm: Error(Internal)).
void packLevels(const Packing& packing, std::span<const uint16_t> levels, int slot,
                std::span<uint8_t> frame);
// The inverse: the levels of slot `slot` read back from the frame of width × height levels (for
// plm: the state whose memory value the cells hold; a value no state writes is Error(Input)).
std::vector<uint16_t> unpackLevels(const Packing& packing, std::span<const uint8_t> frame, int slot,
                                   int width, int height);
// The same for packings whose frame pixels are the levels' (all but plm: Error(Internal)).
std::vector<uint16_t> unpackLevels(const Packing& packing, std::span<const uint8_t> frame, int slot,
                                   size_t pixels);

// encodeLevels then packLevels into a zeroed frame (slot 0 for bitplane packings).
std::vector<uint8_t> encodeFrame(const SlmEncoding& encoding,
                                 std::span<const std::complex<float>> field);

}  // namespace holocast::cgh
