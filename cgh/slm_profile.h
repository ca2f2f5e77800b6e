// SLM profiles: what holocast needs to know about a phase-only spatial light
// modulator to drive it: size, pitch, phase levels, the packing of a level into the frame the
// device takes, refresh rate, wavelength range, and where the device lives (a monitor for the
// display SLMs, a USB vendor/product for the USB-controlled ones).
//
// Profile file (JSON object; every key below is required unless marked optional, no other key
// is allowed, so that a typo is an error and not a silent default):
//   name                 string, the profile's id: the file's stem for built-in profiles
//   vendor, model        strings
//   resolution           [width, height], integers 1 .. 65536
//   pitch_m              pixel pitch, metres, finite > 0
//   bit_depth            the device's native addressing depth in bits, 1 .. 16
//   phase_levels         L, levels the encoding uses over one 2π (uniform rule, spec §7), 2 ..
//                        65536, at most what `packing` carries (cgh/slm_encoding.h)
//   packing              "gray8", "rgb10", "rg16", "bitplane:B" (B = 1 .. 8) or "plm"
//   refresh_hz           frames (or, for bitplane devices, patterns) per second, > 0
//   wavelength_range_m   [min, max], metres, 0 < min <= max
//   fill_factor          (0, 1], or null when not public
//   phase_stroke_rad     the device's maximum phase stroke (> 0) at phase_stroke_wavelength_m
//   phase_stroke_wavelength_m  metres, > 0
//   display              null or {"edid_name": string|null, "connector": string}
//   usb                  null or {"vendor_id": "0xVVVV", "product_id": "0xPPPP"} (hex, 16-bit)
//                        (at least one of display and usb must be given)
//   source               the public data sheet the values come from
//   notes                optional: what is uncertain, what is not modelled
//   plm                  required with packing "plm", refused otherwise: a TI phase light
//                        modulator's memory layout (PlmLayout below), the keys of TI's ti_plm
//                        device database:
//     displacement_ratios     the mirror displacement of phase state k over the largest, 0 first,
//                             1 last, strictly increasing; their count N is the phase_levels
//     max_displacement_ratio  optional, null or in (0, 1]: the fraction of 2π the largest
//                             displacement gives (default (N − 1)/N, TI's convention)
//     memory_lut              N integers: the value written to the memory cells of state k
//     electrode_layout        rows × cols (1 .. 4 each) of bit numbers: cell (r, c) under a mirror,
//                             r from the top, holds that bit of the memory value
//     data_flip               [vertical, horizontal] booleans: flip the memory-cell image
// Built-in profiles: cgh/slm_profiles/*.json, embedded into the library at build time
// (cmake/embed_profiles.cmake), so the binary finds them from any directory.
//
// Errors: a profile that is not JSON, lacks a key, has an unknown key or a value out of range is
// Error(Input) naming the file (or "built-in profile NAME") and the key, in one line; an unknown
// profile name is Error(Usage) listing the known names. Thread safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace holocast::cgh {

// How device levels are laid into the bytes the device takes (cgh/slm_encoding.h says the
// exact bit positions).
enum class PackingKind {
  Gray8,     // 1 byte per pixel: the level (L <= 256)
  Rgb10,     // RGB, 10-bit level: R = level >> 2, G = 0, B = level & 3 (see slm_encoding.h)
  Rg16,      // RGB, 16-bit level: R = level >> 8, G = level & 255, B = 0
  Bitplane,  // RGB, 24 bitplanes: frame (slot) k's bit b in plane k·B + b, planes G0..7 R0..7 B0..7
  Plm,       // RGB, 24 binary bitplanes of memory cells: a TI PLM's electrode layout (PlmLayout)
};

// A TI phase light modulator's memory layout (TI's ti_plm library and its device database; the
// DLP6750 values in cgh/slm_profiles/ti-dlp6750-plm.json). Each phase pixel (mirror) sits on
// rows × cols memory cells; phase state k (0 .. N − 1, in increasing displacement) writes the
// value memoryLut[k] to them, cell (r, c) taking bit electrodeBit[r·cols + c]. The memory-cell
// image is thus (cols·W) × (rows·H) binary pixels, cell (r, c) of pixel (i, j) at column
// cols·i + c and row rows·j + r, then flipped as flipRows / flipCols say (a flip of the memory
// data, not of the image).
struct PlmLayout {
  std::vector<double> displacementRatios;  // N, 0 first, 1 last, strictly increasing
  double maxDisplacementRatio = 0;         // 0: (N − 1)/N
  std::vector<uint8_t> memoryLut;          // N values < 2^(rows·cols)
  int rows = 0, cols = 0;                  // 1 .. 4 each
  std::vector<uint8_t> electrodeBit;       // rows·cols bit numbers
  bool flipRows = false, flipCols = false;

  bool empty() const { return memoryLut.empty(); }
  int states() const { return int(memoryLut.size()); }
  // The phase of state k in radians: ratio_k · scale · 2π, scale = maxDisplacementRatio or
  // (N − 1)/N (TI's ti_plm quantisation convention: the phase range 2π at the device's design
  // wavelength).
  std::vector<double> statePhases() const;
  bool operator==(const PlmLayout&) const = default;
};

struct Packing {
  Packing() = default;
  Packing(PackingKind k, int bits) : kind(k), bitplaneBits(bits) {}

  PackingKind kind = PackingKind::Gray8;
  int bitplaneBits = 1;  // B, bits per level for Bitplane (1 .. 8); slots per frame = 24 / B
  PlmLayout plm;         // Plm only: the memory layout (from the profile)

  int channels() const { return kind == PackingKind::Gray8 ? 1 : 3; }
  // The number of distinct levels a pixel can carry: 256, 1024, 65536, 2^B, or the PLM's states.
  int capacity() const;
  // Holograms one frame carries: 24 / B for Bitplane, 24 for Plm, else 1.
  int slots() const {
    return kind == PackingKind::Bitplane ? 24 / bitplaneBits : kind == PackingKind::Plm ? 24 : 1;
  }
  // Frame pixels per hologram sample along x and y: the PLM's cols and rows, else 1.
  int cellsX() const { return kind == PackingKind::Plm ? plm.cols : 1; }
  int cellsY() const { return kind == PackingKind::Plm ? plm.rows : 1; }
  // Bits per pattern when a controller shows the frame's bitplanes: B for Bitplane, 1 for Plm,
  // else 8.
  int patternBits() const {
    return kind == PackingKind::Bitplane ? bitplaneBits : kind == PackingKind::Plm ? 1 : 8;
  }
  bool operator==(const Packing&) const = default;
};

// "gray8", "rgb10", "rg16", "bitplane" (= bitplane:1), "bitplane:B" with B = 1 .. 8, "plm" (whose
// layout comes from a profile: the returned Packing's plm is empty).
// Error(Usage) naming `option` and the text otherwise.
Packing parsePacking(const std::string& text, const std::string& option);
std::string packingName(const Packing& packing);  // the inverse: "bitplane:4"

struct SlmProfile {
  std::string name, vendor, model;
  int width = 0, height = 0;
  double pitchMetres = 0;
  int bitDepth = 0;
  int phaseLevels = 0;
  Packing packing;
  double refreshHz = 0;
  double wavelengthMinMetres = 0, wavelengthMaxMetres = 0;
  std::optional<double> fillFactor;
  double phaseStrokeRadians = 0, phaseStrokeWavelengthMetres = 0;
  bool hasDisplay = false;
  std::optional<std::string> edidName;  // the monitor's EDID name, when known
  std::string connector;
  std::optional<uint16_t> usbVendorId, usbProductId;
  std::string source, notes;
  std::string origin;  // the file it came from, or "built-in profile NAME"
};

// A profile by built-in name (case-insensitive: "holoeye-pluto-2.1") or by path: a text that
// contains '/' or ends in ".json" is a path. Errors as above.
SlmProfile loadSlmProfile(const std::string& nameOrPath);

// The built-in profiles' names, sorted.
std::vector<std::string> listSlmProfiles();

// Parses one profile's JSON text; `origin` names it in errors.
SlmProfile parseSlmProfile(std::string_view json, const std::string& origin);

}  // namespace holocast::cgh
