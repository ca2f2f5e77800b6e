// spec §7 (kinoform encoding) and §8 (the output files PREFIX.npy, PREFIX.png, PREFIX.json).
//
// writeHologramFiles writes all three files atomically: each goes to a temporary name beside its
// final one and is renamed only when all three are complete; on any failure the temporaries are
// removed and Error(Input) names the file (spec §10: no partial output left behind).
// The temporaries are PREFIX.npy.tmp-<pid> and so on; PREFIX.json is renamed last, so a reader
// that waits for the JSON finds the other two complete. No directory is created: a missing one
// is an error naming it. A target that is a directory is refused before anything is written.
// Sizes that do not match (field.size() != width·height, or a side < 1) are Error(Internal).
// Thread safety: the functions share no state; two threads writing the same PREFIX race.
#pragma once

#include <complex>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace holocast::cgh {

// g = round(256 · wrap(arg H) / 2π) mod 256, wrap into [0, 2π); H = 0 gives 0. Row-major, W×H.
// arg is taken in double; a sample with a NaN or infinite component also gives 0 (a field the
// engine should never make, but the encoder must not turn it into undefined behaviour).
std::vector<uint8_t> encodeKinoform(std::span<const std::complex<float>> field);
// The same into `levels` (field.size() bytes: else Error(Internal)).
void encodeKinoform(std::span<const std::complex<float>> field, std::span<uint8_t> levels);

// XXH3-64 of the field's bytes (complex64, little-endian, row-major), as 16 hex digits.
std::string fieldHash(std::span<const std::complex<float>> field);

// numpy .npy v1.0 bytes of a complex64 array of shape (height, width), C order.
std::vector<uint8_t> npyComplex64(std::span<const std::complex<float>> field, int width,
                                  int height);

// Writes PREFIX.npy, PREFIX.png (the kinoform) and PREFIX.json (metadata as given, with
// "field_hash" added). The field is row-major, row 0 at the top.
void writeHologramFiles(const std::string& prefix, std::span<const std::complex<float>> field,
                        int width, int height, const nlohmann::json& metadata);

// Writes an 8-bit gray PNG atomically (temporary + rename).
void writeGrayPng(const std::string& path, std::span<const uint8_t> pixels, int width, int height);
// PNG bytes of an 8-bit image with 1 (gray) or 3 (RGB, interleaved) channels, row 0 at the top.
std::vector<uint8_t> pngBytes(std::span<const uint8_t> pixels, int width, int height, int channels);
// Writes such a PNG atomically.
void writePng(const std::string& path, std::span<const uint8_t> pixels, int width, int height,
              int channels);

// The PNG bytes of an 8-bit gray image, row 0 at the top; width, height >= 1.
std::vector<uint8_t> grayPng(std::span<const uint8_t> pixels, int width, int height);

// Writes `bytes` to PATH.tmp-<pid> beside PATH and renames it onto PATH, so that a reader sees
// the old file or the whole new one. Creates no directories. On failure removes the temporary
// and throws Error(Input) naming PATH (and the directory, when that is what is missing).
void writeFileAtomically(const std::string& path, std::string_view bytes);

// For a signal handler that ends the process (spec §10): removes the temporaries of every write
// in progress on any thread, and the files of a set already renamed in part, so that an
// interrupted command leaves no partial output. Async-signal-safe: it calls only unlink() and
// reads a fixed table without locks or allocation.
void removeFilesInFlight() noexcept;

}  // namespace holocast::cgh
