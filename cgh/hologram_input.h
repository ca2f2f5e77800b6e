// Reading a hologram back (spec §7, §8): the files that cgh/hologram_output.h writes.
//
// loadHologram(PATH) takes
//   - PREFIX.npy: the complex field, numpy .npy (format version 1.0, 2.0 or 3.0) of dtype '<c8'
//     (complex64, what holocast writes) or '<c16' (complex128; the big-endian '>c8' / '>c16' are
//     accepted too), shape (H, W), C order (Fortran order is read as well). Every sample must be
//     finite.
//   - PREFIX.png: the 8-bit gray kinoform, W×H; gray level g becomes the phase-only sample
//     exp(i 2π g / 256), amplitude 1 (spec §7, without a calibration LUT).
//   - PREFIX.json or a bare PREFIX: PREFIX.npy when it exists, else PREFIX.png.
// The wavelength and the pitch come from the sidecar PREFIX.json (same prefix): its
// "wavelength_m" and "pitch_m" must be finite positive numbers; its "width" and "height", when
// present, must be the image's. Other keys are not read.
// The result's row 0 is the top row (the file's first), as in spec §1.
//
// Errors: a file that is missing, unreadable, truncated, of the wrong dtype, shape or pixel format,
// a sidecar that is missing, not JSON or lacks a key, or sizes that disagree, throw a one-line
// holocast::Error(Input) naming the file and the problem; a PATH of another extension (.txt) is
// Error(Usage).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "holocast/cgh/propagation.h"

namespace holocast::cgh {

ComplexField loadHologram(const std::string& path);

// The same from the bytes of the image and of its sidecar JSON: `imagePath`'s extension (.npy
// or .png) picks the format, and the two paths name the files in messages.
ComplexField decodeHologram(std::span<const uint8_t> image, const std::string& imagePath,
                            std::string_view sidecar, const std::string& sidecarPath);

}  // namespace holocast::cgh
