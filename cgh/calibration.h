// Phase calibration of an SLM: a phase LUT (phase at the laser's wavelength ->
// device level) and a flatness (wavefront) correction map added to the phase before quantisation.
// cgh/slm_encoding.h applies both; gpu/slm_encode_pass.h does the same on the device.
//
// PhaseLut: N entries (2 .. 65536), entry k the device level (0 .. 65535) that gives the phase
// 2π·k/N; a phase of u cycles (u in [0, 1)) takes entry round(N·u) mod N — the nearest entry, as
// spec §7's uniform rule takes the nearest level. LUT files read by loadPhaseLut, by extension:
//   .csv  a header line, then one row a line, comma-separated, spaces around values allowed:
//           "level"              N rows: entry k = row k.
//           "phase_rad,level"    N rows with phase_rad = 2π·k/N (within 1e-6 rad): the uniform
//                                table written out; other phases are refused (resample first).
//           "level,phase_rad"    a measured response: the phase each device level gives (any
//                                real, taken modulo 2π), levels strictly increasing; holocast
//                                inverts it into a 4096-entry table, entry k = the level whose
//                                phase is circularly nearest 2π·k/4096 (ties: the lower level).
//                                This is how non-uniform devices (TI's PLM) are quantised.
//         or no header: rows "index,value" (index 0, 1, 2, ... in order), the headerless
//         two-column CSV of LUT exports such as Hamamatsu's LCOS-SLM tools.
//   .lut, .blt, .txt  plain text, one entry a line, values separated by spaces, tabs or a comma:
//         "index value" (index 0, 1, 2, ... in order: Meadowlark's .lut/.blt text LUTs, e.g. 256
//         lines "0 0" ... "255 1877") or a single "value" column (HOLOEYE-style gamma/LUT text
//         exports, one level a line). Lines starting with '#' or ';' are comments.
//   .json {"levels": [N integers], "wavelength_m": λ (optional)} or
//         {"level_phase_rad": [phase of level 0, 1, ...], "wavelength_m": λ (optional)} (a
//         response, inverted as above).
// Blank lines are ignored everywhere; CR LF line ends are accepted. Anything else — a row with a
// different number of columns, a non-integer level, a level > 65535, indices out of order, a
// non-uniform phase column, fewer than 2 entries — is refused with Error(Input) naming the file
// and line: "lut.csv:7: level '2.5' is not an integer 0..65535". The vendor formats are read as
// described here; holocast has not been checked against every vendor's files (none is in git).
//
// CorrectionMap: a W×H image (PNG, BMP, or binary PGM/PPM; 8-bit gray or RGB with R = G = B,
// or 16-bit gray PNG; 16-bit PNM is refused: Debian's stb 2.27 byte-swaps it) whose
// level v adds v / twoPiLevel cycles of phase (wrapped into [0, 1)) at its pixel; twoPiLevel 0
// means the image's full range (256 for 8-bit, 65536 for 16-bit images).
// Vendors ship flatness corrections this way (e.g. Hamamatsu's per-unit correction BMPs, with the
// 2π level for the wavelength given by the vendor: pass it as twoPiLevel). The image must be the
// SLM's size (else Error(Input) naming both sizes). Row 0 of the image is the SLM's top row.
//
// Ownership: plain values. Thread safety: pure functions.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace holocast::cgh {

struct PhaseLut {
  std::vector<uint16_t> levels;  // N entries; entry k: the level for phase 2π·k/N
  double wavelengthMetres = 0;   // as the file states it; 0 when it does not
  std::string origin;            // the file, for messages

  bool empty() const { return levels.empty(); }
  // The entry for a phase of `cycles` in [0, 1): levels[round(N·cycles) mod N].
  uint16_t levelFor(double cycles) const;
  uint16_t maxLevel() const;
};

PhaseLut loadPhaseLut(const std::string& path);

// The same from text; `extension` (".csv", ".lut", ".blt", ".txt", ".json") picks the format.
PhaseLut parsePhaseLut(std::string_view text, const std::string& extension,
                       const std::string& origin);

// Inverts a measured response (the phase in radians of each device level 0, 1, ...) into an
// `entries`-entry LUT: entry k is the level whose phase is circularly nearest 2π·k/entries.
PhaseLut lutFromLevelPhases(std::span<const double> phaseOfLevel, int entries,
                            const std::string& origin);

struct CorrectionMap {
  int width = 0, height = 0;
  std::vector<float> cycles;  // width·height, row-major, row 0 at the top; each in [0, 1)
  std::string origin;

  bool empty() const { return cycles.empty(); }
};

CorrectionMap loadCorrectionMap(const std::string& path, int width, int height,
                                double twoPiLevel = 0);

// The same from the image file's bytes in memory; `origin` names it in messages.
CorrectionMap decodeCorrectionMap(std::span<const uint8_t> bytes, int width, int height,
                                  double twoPiLevel, const std::string& origin);

// From image levels already in memory (bits: 8 or 16, for the twoPiLevel = 0 default).
CorrectionMap correctionFromLevels(std::span<const uint16_t> levels, int width, int height,
                                   int bits, double twoPiLevel, const std::string& origin);

}  // namespace holocast::cgh
