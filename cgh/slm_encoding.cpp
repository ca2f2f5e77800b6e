#include "holocast/cgh/slm_encoding.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"
#include "holocast/cgh/units.h"

namespace holocast::cgh {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// double(1/2π); gpu/shaders/slm_encode.comp uses the same literal, so both round it alike.
constexpr double kInvTwoPi = 0.159154943091895335768883763372514362034459645740456448747667;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

// A bare decimal number (what cycles per pixel are written as), fully consumed.
bool bareNumber(const std::string& text, double& value) {
  if (text.empty()) return false;
  for (char c : text)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ||
          c == 'e' || c == 'E'))
      return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

}  // namespace

Blaze blazeFromAngles(double angleX, double angleY, double wavelength, double pitch) {
  if (!(wavelength > 0) || !(pitch > 0) || !std::isfinite(wavelength) || !std::isfinite(pitch))
    throwUsage("blaze angle: needs a wavelength and a pitch > 0");
  return {pitch * std::sin(angleX) / wavelength, pitch * std::sin(angleY) / wavelength};
}

double blazeAngle(double cyclesPerPixel, double wavelength, double pitch) {
  return std::asin(wavelength * cyclesPerPixel / pitch);
}

Blaze parseBlaze(const std::string& text, double wavelength, double pitch,
                 const std::string& option) {
  size_t comma = text.find(',');
  std::string parts[2] = {text.substr(0, comma),
                          comma == std::string::npos ? std::string("0") : text.substr(comma + 1)};
  if (parts[0].empty() || parts[1].empty() || parts[1].find(',') != std::string::npos)
    throwUsage(
        concat(option, ": '", text,
               "' should be FX,FY or FX (cycles per pixel, e.g. 0.125,0) or angles (0.5deg,0deg)"));
  double f[2];
  for (int axis = 0; axis < 2; ++axis) {
    if (bareNumber(parts[axis], f[axis])) continue;
    double angle = cgh::parseAngle(parts[axis], option);
    if (!(wavelength > 0) || !(pitch > 0))
      throwUsage(
          concat(option, ": the angle '", parts[axis], "' needs the wavelength and the pitch"));
    if (!(std::abs(angle) < std::numbers::pi / 2))
      throwUsage(concat(option, ": the angle '", parts[axis], "' is not within (-90deg, 90deg)"));
    f[axis] = pitch * std::sin(angle) / wavelength;
  }
  for (int axis = 0; axis < 2; ++axis)
    if (std::abs(f[axis]) > 0.5)
      throwUsage(
          concat(option, ": '", text, "' asks for ", number(f[axis]),
                 " cycles per pixel; the SLM samples at most 0.5 (sin theta <= lambda/(2p))"));
  return {f[0], f[1]};
}

double parseLensFocal(const std::string& text, const std::string& option) {
  double focal = cgh::parseLength(text, option);
  if (focal == 0 || !std::isfinite(focal))
    throwUsage(
        concat(option, ": '", text, "' must be a finite, nonzero focal length (e.g. 250mm)"));
  return focal;
}

bool SlmEncoding::hasCarrier() const {
  return blaze.cyclesPerPixelX != 0 || blaze.cyclesPerPixelY != 0 || lensFocalMetres != 0;
}

bool SlmEncoding::plainKinoform() const {
  return !hasCarrier() && correction.empty() && indexCount() == 256;
}

double SlmEncoding::lensCoefficient() const {
  if (lensFocalMetres == 0) return 0;
  return pitchMetres * pitchMetres / (2.0 * wavelengthMetres * lensFocalMetres);
}

void SlmEncoding::validate() const {
  const std::string size = concat(std::to_string(width), "x", std::to_string(height));
  if (width < 1 || height < 1 || width > 65536 || height > 65536)
    throwUsage(concat("SLM encoding: size ", size, " is not within 1x1 .. 65536x65536"));
  if (packing.kind == PackingKind::Plm && packing.plm.empty())
    throwUsage(
        "--packing plm: needs a PLM's memory layout: --slm ti-dlp6750-plm, or a profile with a "
        "\"plm\" object");
  if (packing.kind == PackingKind::Bitplane &&
      (packing.bitplaneBits < 1 || packing.bitplaneBits > 8))
    throwUsage(
        concat("--packing: bitplane:", std::to_string(packing.bitplaneBits), " needs 1..8 bits"));
  if (lut.empty()) {
    if (phaseLevels < 2 || phaseLevels > packing.capacity())
      throwUsage(concat("SLM encoding: ", std::to_string(phaseLevels),
                        " phase levels, but packing ", packingName(packing), " carries 2..",
                        std::to_string(packing.capacity())));
  } else {
    if (lut.levels.size() < 2 || lut.levels.size() > 65536)
      throwUsage(concat("--lut ", lut.origin, ": ", std::to_string(lut.levels.size()),
                        " entries, a LUT has 2..65536"));
    if (int(lut.maxLevel()) >= packing.capacity())
      throwUsage(concat("--lut ", lut.origin, ": level ", std::to_string(lut.maxLevel()),
                        " does not fit packing ", packingName(packing), " (levels 0..",
                        std::to_string(packing.capacity() - 1), ")"));
  }
  for (double f : {blaze.cyclesPerPixelX, blaze.cyclesPerPixelY})
    if (!std::isfinite(f) || std::abs(f) > 0.5)
      throwUsage(
          concat("--blaze: ", number(f), " cycles per pixel is beyond the 0.5 the SLM samples"));
  if (lensFocalMetres != 0) {
    if (!std::isfinite(lensFocalMetres)) throwUsage("--lens: the focal length must be finite");
    if (!(wavelengthMetres > 0) || !(pitchMetres > 0) || !std::isfinite(wavelengthMetres) ||
        !std::isfinite(pitchMetres))
      throwUsage("--lens: needs the wavelength and the pitch (finite, > 0)");
  }
  if (!correction.empty() && (correction.width != width || correction.height != height ||
                              correction.cycles.size() != size_t(width) * size_t(height)))
    throwUsage(concat("--correction ", correction.origin, ": ", std::to_string(correction.width),
                      "x", std::to_string(correction.height), ", the SLM is ", size));
}

SlmEncoding encodingForProfile(const SlmProfile& profile, double wavelengthMetres) {
  SlmEncoding e;
  e.width = profile.width;
  e.height = profile.height;
  e.pitchMetres = profile.pitchMetres;
  e.wavelengthMetres = wavelengthMetres;
  e.phaseLevels = profile.phaseLevels;
  e.packing = profile.packing;
  if (e.packing.kind == PackingKind::Plm) {
    const std::vector<double> phases = e.packing.plm.statePhases();
    e.lut = lutFromLevelPhases(phases, 65536, concat(profile.origin, " (its PLM state phases)"));
  }
  return e;
}

double carrierCycles(const SlmEncoding& e, int i, int j) {
  const double centreX = 0.5 * double(e.width - 1), centreY = 0.5 * double(e.height - 1);
  const double x = double(i) - centreX, y = centreY - double(j);
  const double a = e.lensCoefficient();
  double c = e.blaze.cyclesPerPixelX * x + e.blaze.cyclesPerPixelY * y;
  c = c - a * (x * x + y * y);
  return c - std::floor(c);
}

void encodeLevels(const SlmEncoding& e, std::span<const std::complex<float>> field,
                  std::span<uint16_t> levels) {
  const size_t samples = size_t(e.width) * size_t(e.height);
  if (field.size() != samples || levels.size() != samples)
    throw Error(ErrorKind::Internal,
                concat("encodeLevels: field ", std::to_string(field.size()), ", levels ",
                       std::to_string(levels.size()), " samples for ", std::to_string(e.width), "x",
                       std::to_string(e.height)));
  const int n = e.indexCount();
  const bool hasLut = !e.lut.empty();
  if (e.plainKinoform()) {
    // cgh::encodeKinoform's arithmetic, operation for operation.
    for (size_t k = 0; k < samples; ++k) {
      double re = field[k].real(), im = field[k].imag();
      int index = 0;
      if (!((re == 0 && im == 0) || !std::isfinite(re) || !std::isfinite(im))) {
        double phase = std::atan2(im, re);
        if (phase < 0) phase += kTwoPi;
        index = static_cast<int>(std::round(256.0 * phase / kTwoPi)) % 256;
      }
      levels[k] = hasLut ? e.lut.levels[size_t(index)] : uint16_t(index);
    }
    return;
  }
  const bool carrier = e.hasCarrier();
  const bool correction = !e.correction.empty();
  for (int j = 0; j < e.height; ++j) {
    for (int i = 0; i < e.width; ++i) {
      const size_t k = size_t(j) * size_t(e.width) + size_t(i);
      double re = field[k].real(), im = field[k].imag();
      double u = 0;
      if (std::isfinite(re) && std::isfinite(im) && !(re == 0 && im == 0))
        u = std::atan2(im, re) * kInvTwoPi;
      if (carrier) u = u + carrierCycles(e, i, j);
      if (correction) u = u + double(e.correction.cycles[k]);
      u = u - std::floor(u);
      int index = int(std::floor(double(n) * u + 0.5)) % n;
      levels[k] = hasLut ? e.lut.levels[size_t(index)] : uint16_t(index);
    }
  }
}

std::vector<uint16_t> encodeLevels(const SlmEncoding& e,
                                   std::span<const std::complex<float>> field) {
  std::vector<uint16_t> levels(size_t(e.width) * size_t(e.height));
  encodeLevels(e, field, levels);
  return levels;
}

namespace {

// Bitplane p (0..23: G0..7, R0..7, B0..7) of an R, G, B pixel as a mask of its three bytes.
// Sets the bitplanes in `mask` (bit p: plane p, G0..7, R0..7, B0..7) of an R, G, B pixel to
// those of `planes`, leaving the others.
void setPlanes(uint8_t* rgb, uint32_t mask, uint32_t planes) {
  planes &= mask;
  rgb[0] = uint8_t((rgb[0] & ~(mask >> 8)) | (planes >> 8));
  rgb[1] = uint8_t((rgb[1] & ~mask) | planes);
  rgb[2] = uint8_t((rgb[2] & ~(mask >> 16)) | (planes >> 16));
}

// The planes a slot owns (all slots' for kAllSlots) and a level's bits placed there.
uint32_t slotMask(int slots, int bits, int slot) {
  const uint32_t one = (1u << bits) - 1u;
  return slot == kAllSlots ? (1u << (slots * bits)) - 1u : one << (slot * bits);
}

uint32_t slotPlanes(uint32_t level, int slots, int bits, int slot) {
  if (slot != kAllSlots) return level << (slot * bits);
  uint32_t planes = 0;
  for (int s = 0; s < slots; ++s) planes |= level << (s * bits);
  return planes;
}

bool getPlane(const uint8_t* rgb, int plane) {
  const int channel = plane < 8 ? 1 : plane < 16 ? 0 : 2;
  return (rgb[channel] >> (plane & 7)) & 1;
}

void checkPlm(const Packing& packing, size_t levels, int width, size_t frameBytes,
              const char* what) {
  const PlmLayout& plm = packing.plm;
  if (plm.empty() || width < 1 || levels % size_t(width) != 0 ||
      frameBytes != levels * size_t(plm.rows * plm.cols) * 3)
    throw Error(ErrorKind::Internal,
                concat(what, ": plm frame of ", std::to_string(frameBytes), " bytes for ",
                       std::to_string(levels), " levels, ", std::to_string(width), " a row"));
}

// Frame pixel (X, Y) of cell (r, c) under pixel (i, j), after the data flip.
size_t plmCell(const PlmLayout& plm, int width, int height, int i, int j, int r, int c) {
  const int frameWidth = width * plm.cols, frameHeight = height * plm.rows;
  int x = i * plm.cols + c, y = j * plm.rows + r;
  if (plm.flipCols) x = frameWidth - 1 - x;
  if (plm.flipRows) y = frameHeight - 1 - y;
  return size_t(y) * size_t(frameWidth) + size_t(x);
}

}  // namespace

void packLevels(const Packing& packing, std::span<const uint16_t> levels, int width, int slot,
                std::span<uint8_t> frame) {
  if (packing.kind != PackingKind::Plm) return packLevels(packing, levels, slot, frame);
  checkPlm(packing, levels.size(), width, frame.size(), "packLevels");
  if (slot != kAllSlots && (slot < 0 || slot >= packing.slots()))
    throw Error(ErrorKind::Internal, concat("packLevels: slot ", std::to_string(slot), " of ",
                                            std::to_string(packing.slots())));
  const PlmLayout& plm = packing.plm;
  const int height = int(levels.size() / size_t(width));
  const uint32_t mask = slotMask(24, 1, slot);
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      const uint16_t state = levels[size_t(j) * size_t(width) + size_t(i)];
      if (state >= plm.memoryLut.size())
        throw Error(ErrorKind::Internal, concat("packLevels: PLM state ", std::to_string(state),
                                                " of ", std::to_string(plm.states())));
      const uint32_t memory = plm.memoryLut[state];
      for (int r = 0; r < plm.rows; ++r)
        for (int c = 0; c < plm.cols; ++c) {
          const uint32_t bit = (memory >> plm.electrodeBit[size_t(r * plm.cols + c)]) & 1u;
          setPlanes(&frame[3 * plmCell(plm, width, height, i, j, r, c)], mask,
                    slotPlanes(bit, 24, 1, slot));
        }
    }
}

void packLevels(const Packing& packing, std::span<const uint16_t> levels, int slot,
                std::span<uint8_t> frame) {
  if (packing.kind == PackingKind::Plm)
    throw Error(ErrorKind::Internal, "packLevels: the plm packing needs the row width");
  const size_t channels = size_t(packing.channels());
  if (frame.size() != levels.size() * channels)
    throw Error(ErrorKind::Internal,
                concat("packLevels: frame of ", std::to_string(frame.size()), " bytes for ",
                       std::to_string(levels.size()), " pixels"));
  if (slot != kAllSlots && (slot < 0 || slot >= packing.slots()))
    throw Error(ErrorKind::Internal, concat("packLevels: slot ", std::to_string(slot), " of ",
                                            std::to_string(packing.slots())));
  switch (packing.kind) {
    case PackingKind::Gray8:
      for (size_t p = 0; p < levels.size(); ++p) frame[p] = uint8_t(levels[p]);
      break;
    case PackingKind::Rgb10:
      for (size_t p = 0; p < levels.size(); ++p) {
        frame[3 * p] = uint8_t((levels[p] >> 2) & 0xFF);
        frame[3 * p + 1] = 0;
        frame[3 * p + 2] = uint8_t(levels[p] & 3);
      }
      break;
    case PackingKind::Rg16:
      for (size_t p = 0; p < levels.size(); ++p) {
        frame[3 * p] = uint8_t(levels[p] >> 8);
        frame[3 * p + 1] = uint8_t(levels[p] & 0xFF);
        frame[3 * p + 2] = 0;
      }
      break;
    case PackingKind::Plm:
      break;  // refused above
    case PackingKind::Bitplane: {
      const int bits = packing.bitplaneBits, slots = packing.slots();
      const uint32_t mask = slotMask(slots, bits, slot);
      for (size_t p = 0; p < levels.size(); ++p)
        setPlanes(&frame[3 * p], mask, slotPlanes(levels[p], slots, bits, slot));
      break;
    }
  }
}

std::vector<uint16_t> unpackLevels(const Packing& packing, std::span<const uint8_t> frame, int slot,
                                   int width, int height) {
  if (packing.kind != PackingKind::Plm)
    return unpackLevels(packing, frame, slot, size_t(width) * size_t(height));
  checkPlm(packing, size_t(width) * size_t(height), width, frame.size(), "unpackLevels");
  if (slot < 0 || slot >= packing.slots())
    throw Error(ErrorKind::Internal, concat("unpackLevels: slot ", std::to_string(slot), " of ",
                                            std::to_string(packing.slots())));
  const PlmLayout& plm = packing.plm;
  std::vector<int> stateOf(256, -1);
  for (size_t k = 0; k < plm.memoryLut.size(); ++k) stateOf[plm.memoryLut[k]] = int(k);
  std::vector<uint16_t> levels(size_t(width) * size_t(height));
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      uint32_t memory = 0;
      for (int r = 0; r < plm.rows; ++r)
        for (int c = 0; c < plm.cols; ++c)
          if (getPlane(&frame[3 * plmCell(plm, width, height, i, j, r, c)], slot))
            memory |= 1u << plm.electrodeBit[size_t(r * plm.cols + c)];
      if (stateOf[memory] < 0)
        throwInput(concat("unpackLevels: pixel (", std::to_string(i), ", ", std::to_string(j),
                          ") holds memory value ", std::to_string(memory),
                          ", which no PLM state writes"));
      levels[size_t(j) * size_t(width) + size_t(i)] = uint16_t(stateOf[memory]);
    }
  return levels;
}

std::vector<uint16_t> unpackLevels(const Packing& packing, std::span<const uint8_t> frame, int slot,
                                   size_t pixels) {
  if (packing.kind == PackingKind::Plm)
    throw Error(ErrorKind::Internal, "unpackLevels: the plm packing needs the frame's size");
  const size_t channels = size_t(packing.channels());
  if (frame.size() != pixels * channels || slot < 0 || slot >= packing.slots())
    throw Error(ErrorKind::Internal,
                concat("unpackLevels: frame of ", std::to_string(frame.size()), " bytes for ",
                       std::to_string(pixels), " pixels, slot ", std::to_string(slot)));
  std::vector<uint16_t> levels(pixels);
  for (size_t p = 0; p < pixels; ++p) {
    switch (packing.kind) {
      case PackingKind::Gray8:
        levels[p] = frame[p];
        break;
      case PackingKind::Rgb10:
        levels[p] = uint16_t((frame[3 * p] << 2) | (frame[3 * p + 2] & 3));
        break;
      case PackingKind::Rg16:
        levels[p] = uint16_t((frame[3 * p] << 8) | frame[3 * p + 1]);
        break;
      case PackingKind::Plm:
        break;  // refused above
      case PackingKind::Bitplane: {
        const uint32_t planes = uint32_t(frame[3 * p + 1]) | (uint32_t(frame[3 * p]) << 8) |
                                (uint32_t(frame[3 * p + 2]) << 16);
        levels[p] = uint16_t((planes >> (slot * packing.bitplaneBits)) &
                             ((1u << packing.bitplaneBits) - 1u));
        break;
      }
    }
  }
  return levels;
}

std::vector<uint8_t> encodeFrame(const SlmEncoding& e, std::span<const std::complex<float>> field) {
  e.validate();
  std::vector<uint16_t> levels = encodeLevels(e, field);
  std::vector<uint8_t> frame(e.frameBytes(), 0);
  packLevels(e.packing, levels, e.width, 0, frame);
  return frame;
}

}  // namespace holocast::cgh
