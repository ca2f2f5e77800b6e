// Flatness (correction) maps (cgh/calibration.h): the input is one byte choosing the 2π level
// (the default, vendor values, and values the CLI must refuse), then the image file. The SLM's
// size is the one the image's header states (read here, not by stb_image, which must see only
// what the decoder lets through), so that the decoder gets past the size check. An accepted map
// holds one phase in [0, 1) per pixel.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <span>

#include "holocast/cgh/calibration.h"
#include "tests/fuzz/fuzz_support.h"

using namespace holocast;

namespace {

// A real SLM is at most 4096 x 2400 or so; a larger image only tests the allocator.
constexpr uint64_t kMaxPixels = uint64_t(1) << 24;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPiLevels[] = {0, 256, 65536, 213.5, 1, -1, kNan, kInf};

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3]; }
int32_t le32(const uint8_t* p) {
  return int32_t(uint32_t(p[0]) | p[1] << 8 | p[2] << 16 | uint32_t(p[3]) << 24);
}

// The size a PNG, BMP or PNM header states; 1x1 when there is none.
void headerSize(std::span<const uint8_t> b, uint64_t& width, uint64_t& height) {
  width = height = 1;
  if (b.size() >= 24 && std::memcmp(b.data(), "\x89PNG", 4) == 0) {
    width = be32(b.data() + 16);
    height = be32(b.data() + 20);
  } else if (b.size() >= 26 && b[0] == 'B' && b[1] == 'M') {
    width = uint64_t(std::abs(int64_t(le32(b.data() + 18))));
    height = uint64_t(std::abs(int64_t(le32(b.data() + 22))));
  } else if (b.size() >= 2 && b[0] == 'P') {
    uint64_t sides[2] = {1, 1};
    size_t at = 2;
    for (uint64_t& side : sides) {
      while (at < b.size() && (b[at] == '#' || !(b[at] >= '0' && b[at] <= '9'))) {
        if (b[at] == '#')
          while (at < b.size() && b[at] != '\n') ++at;
        else
          ++at;
      }
      side = 0;
      for (int digits = 0; at < b.size() && b[at] >= '0' && b[at] <= '9' && digits < 12; ++digits)
        side = side * 10 + uint64_t(b[at++] - '0');
    }
    width = sides[0];
    height = sides[1];
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const double twoPiLevel = kTwoPiLevels[data[0] % std::size(kTwoPiLevels)];
  const std::span<const uint8_t> image(data + 1, size - 1);
  uint64_t w = 1, h = 1;
  headerSize(image, w, h);
  if (w < 1 || h < 1 || w * h > kMaxPixels) return 0;
  const int width = int(w), height = int(h);
  cgh::CorrectionMap map;
  if (!fuzz::attempt(
          [&] { map = cgh::decodeCorrectionMap(image, width, height, twoPiLevel, "fuzz.png"); }))
    return 0;
  fuzz::require(map.width == width && map.height == height &&
                    map.cycles.size() == size_t(width) * size_t(height),
                "the map is not the SLM's size");
  for (float c : map.cycles) fuzz::require(c >= 0 && c < 1, "a correction outside [0, 1)");
  return 0;
}
