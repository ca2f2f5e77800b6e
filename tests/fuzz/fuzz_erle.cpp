// The DLPC900's enhanced RLE (device/erle.h). The input is a 4-byte header (two 16-bit numbers,
// LSB first, giving a width and a height of 1 .. 65535, the pattern image header's range, cut
// to at most kMaxPixels pixels) and a body that is used twice: as an encoded stream, which
// erleDecode must decode or refuse with Error(Input) (and what it decodes must survive encode ->
// decode), and, repeated to fill the image, as pixels, which erleEncode -> erleDecode must
// reproduce exactly.
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "holocast/device/erle.h"
#include "tests/fuzz/fuzz_support.h"

using namespace holocast;
using fuzz::require;

namespace {

// Wide enough for counts past 127 (two-byte counts) and past kErleMaxCount (split runs); more
// pixels only slow every run.
constexpr size_t kMaxPixels = size_t(1) << 15;

void roundTrip(const std::vector<uint8_t>& rgb, int width, int height) {
  // What uploadPatternImage sends: the 48-byte header, then the erleEncode body.
  const std::vector<uint8_t> image = device::encodePatternImage(rgb, width, height);
  require(image.size() > 48, "encodePatternImage wrote no body");
  const uint8_t* h = image.data();
  require(std::memcmp(h, "Spld", 4) == 0 && (h[4] | h[5] << 8) == width &&
              (h[6] | h[7] << 8) == height && h[25] == 2,
          "the header's signature, size or compression");
  const uint32_t bodyBytes =
      uint32_t(h[8]) | uint32_t(h[9]) << 8 | uint32_t(h[10]) << 16 | uint32_t(h[11]) << 24;
  require(bodyBytes == image.size() - 48, "the header's byte count is not the body's");
  const std::span<const uint8_t> body(image.data() + 48, image.size() - 48);
  std::vector<uint8_t> decoded;
  require(fuzz::attempt([&] { decoded = device::erleDecode(body, width, height); }),
          "erleDecode refuses what erleEncode wrote");
  require(decoded == rgb, "erleEncode -> erleDecode does not reproduce the image");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  size_t width = 1 + (size_t(data[0]) | size_t(data[1]) << 8) % 0xFFFF;
  size_t height = 1 + (size_t(data[2]) | size_t(data[3]) << 8) % 0xFFFF;
  if (width > kMaxPixels) width = kMaxPixels;
  if (width * height > kMaxPixels) height = kMaxPixels / width;
  const std::span<const uint8_t> body(data + 4, size - 4);
  const int w = int(width), h = int(height);

  std::vector<uint8_t> decoded;
  if (fuzz::attempt([&] { decoded = device::erleDecode(body, w, h); }, {ErrorKind::Input})) {
    require(decoded.size() == 3 * width * height, "erleDecode's image is not 3 bytes a pixel");
    roundTrip(decoded, w, h);
  }
  if (body.empty()) return 0;
  std::vector<uint8_t> rgb(3 * width * height);
  for (size_t k = 0; k < rgb.size(); ++k) rgb[k] = body[k % body.size()];
  roundTrip(rgb, w, h);
  return 0;
}
