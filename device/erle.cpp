// Enhanced run-length encoding of the DLPC900 (guide DLPU018J §2.4.3.2, Table 2-115); the codes
// are listed in erle.h, with what they were checked against. The encoder is greedy, one line at
// a time: at each position it takes the longest of "copy from the line above" and "repeat this
// pixel" (a copy when it is at least as long, as TI's RLE_CompressBMPSpl decides), and otherwise
// gathers uncompressed pixels up to the next place where a repeat or a copy of two or more
// begins (TI's encoder stops at a copy of one already; both are valid streams).
#include "holocast/device/erle.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"

namespace holocast::device {

namespace {

void putCount(std::vector<uint8_t>& out, int n) {
  if (n < 128) {
    out.push_back(static_cast<uint8_t>(n));
  } else {
    out.push_back(static_cast<uint8_t>((n & 0x7F) | 0x80));
    out.push_back(static_cast<uint8_t>(n >> 7));
  }
}

void checkImage(size_t bytes, int width, int height, const char* what) {
  if (width < 1 || height < 1)
    throw Error(ErrorKind::Usage, concat(what, ": image size ", std::to_string(width), "x",
                                      std::to_string(height), " must be at least 1x1"));
  if (bytes != 3ull * static_cast<size_t>(width) * static_cast<size_t>(height))
    throw Error(ErrorKind::Usage, concat(what, ": ", std::to_string(bytes), " bytes for a ",
                                      std::to_string(width), "x", std::to_string(height),
                                      " image of 3-byte pixels"));
}

}  // namespace

std::vector<uint8_t> erleEncode(std::span<const uint8_t> rgb, int width, int height) {
  checkImage(rgb.size(), width, height, "ERLE encode");
  const size_t w = static_cast<size_t>(width);
  const uint8_t* pixels = rgb.data();
  auto equal = [](const uint8_t* a, const uint8_t* b) { return std::memcmp(a, b, 3) == 0; };
  std::vector<uint8_t> out;
  out.reserve(rgb.size() / 8 + 16);
  for (int y = 0; y < height; ++y) {
    const uint8_t* line = pixels + 3 * w * static_cast<size_t>(y);
    const uint8_t* above = y > 0 ? line - 3 * w : nullptr;
    auto sameAsAbove = [&](size_t x) { return above && equal(line + 3 * x, above + 3 * x); };
    auto sameAsNext = [&](size_t x) { return x + 1 < w && equal(line + 3 * x, line + 3 * x + 3); };
    size_t x = 0;
    while (x < w) {
      const size_t limit = std::min(w, x + kErleMaxCount);
      size_t copy = 0;
      while (x + copy < limit && sameAsAbove(x + copy)) ++copy;
      size_t run = 1;
      while (x + run < limit && equal(line + 3 * x, line + 3 * (x + run))) ++run;
      if (copy >= 1 && copy >= run) {
        out.push_back(0x00);
        out.push_back(0x01);
        putCount(out, static_cast<int>(copy));
        x += copy;
        continue;
      }
      if (run >= 2) {
        putCount(out, static_cast<int>(run));
        out.insert(out.end(), line + 3 * x, line + 3 * x + 3);
        x += run;
        continue;
      }
      // Uncompressed pixels until a repeat or a copy of two or more would start.
      size_t end = x + 1;
      while (end < limit && !sameAsNext(end) && !(sameAsAbove(end) && end + 1 < w &&
                                                  sameAsAbove(end + 1)))
        ++end;
      const size_t n = end - x;
      if (n == 1) {
        out.push_back(0x01);  // a lone pixel: repeat once (00 01 is the copy code)
      } else {
        out.push_back(0x00);
        putCount(out, static_cast<int>(n));
      }
      out.insert(out.end(), line + 3 * x, line + 3 * end);
      x = end;
    }
    out.push_back(0x00);  // end of line
    out.push_back(0x00);
  }
  out.push_back(0x00);  // end of image
  out.push_back(0x01);
  out.push_back(0x00);
  return out;
}

std::vector<uint8_t> erleDecode(std::span<const uint8_t> encoded, int width, int height) {
  if (width < 1 || height < 1)
    throw Error(ErrorKind::Usage, concat("ERLE decode: image size ", std::to_string(width), "x",
                                      std::to_string(height), " must be at least 1x1"));
  const size_t w = static_cast<size_t>(width), h = static_cast<size_t>(height);
  std::vector<uint8_t> rgb(3 * w * h);
  size_t at = 0, x = 0, y = 0;
  auto fail = [&](const std::string& why) -> void {
    throw Error(ErrorKind::Input, concat("ERLE stream, byte ", std::to_string(at), " (line ",
                                      std::to_string(y), ", column ", std::to_string(x),
                                      "): ", why));
  };
  auto next = [&]() -> uint8_t {
    if (at >= encoded.size()) fail("truncated (no end-of-image code)");
    return encoded[at++];
  };
  auto count = [&](uint8_t first) -> size_t {
    if (first < 0x80) return first;
    return static_cast<size_t>(first & 0x7F) | (static_cast<size_t>(next()) << 7);
  };
  auto room = [&](size_t n) {
    if (y >= h) fail("pixels after the last line");
    if (x + n > w) fail(concat(std::to_string(n), " pixels overrun the ", std::to_string(w),
                            "-pixel line"));
  };
  auto pixel = [&](size_t column) { return rgb.data() + 3 * (y * w + column); };
  // A full line with no end-of-line code (TI's RLE_CompressBMPSpl writes none) ends when the
  // next line's first code comes.
  auto startPixels = [&] {
    if (x == w) {
      ++y;
      x = 0;
    }
  };
  while (true) {
    const size_t codeAt = at;
    const uint8_t b0 = next();
    if (b0 != 0) {  // repeat the following pixel n times
      const size_t n = count(b0);
      uint8_t p[3] = {next(), next(), next()};
      at = codeAt;  // report the code's offset if it does not fit
      startPixels();
      room(n);
      at = codeAt + (b0 < 0x80 ? 1 : 2) + 3;
      for (size_t i = 0; i < n; ++i) std::memcpy(pixel(x + i), p, 3);
      x += n;
      continue;
    }
    const uint8_t b1 = next();
    if (b1 == 0) {  // end of line
      if (y >= h) fail("end of line after the last line");
      if (x != w) fail(concat("end of line after ", std::to_string(x), " of ", std::to_string(w),
                           " pixels"));
      ++y;
      x = 0;
      continue;
    }
    if (b1 == 1) {
      const size_t n = count(next());
      if (n == 0) {  // end of image; the last line's end-of-line code may be left out
        if (y + 1 == h && x == w) {
          ++y;
          x = 0;
        }
        if (y != h || x != 0)
          fail(concat("end of image after ", std::to_string(y), " of ", std::to_string(h),
                   " lines"));
        return rgb;
      }
      startPixels();
      if (y == 0) fail("copy from the line above on the first line");
      room(n);
      std::memcpy(pixel(x), pixel(x) - 3 * w, 3 * n);
      x += n;
      continue;
    }
    const size_t n = count(b1);  // n uncompressed pixels
    startPixels();
    room(n);
    if (encoded.size() - at < 3 * n) fail("truncated inside uncompressed pixels");
    std::memcpy(pixel(x), encoded.data() + at, 3 * n);
    at += 3 * n;
    x += n;
  }
}

std::array<uint8_t, 48> patternImageHeader(int width, int height, uint32_t bodyBytes,
                                           ImageCompression compression) {
  if (width < 1 || width > 0xFFFF || height < 1 || height > 0xFFFF)
    throw Error(ErrorKind::Usage, concat("DLPC900 image header: size ", std::to_string(width), "x",
                                      std::to_string(height), " is out of range 1..65535"));
  std::array<uint8_t, 48> header{};
  const uint8_t signature[4] = {0x53, 0x70, 0x6C, 0x64};  // "Spld"
  std::copy(signature, signature + 4, header.begin());
  header[4] = static_cast<uint8_t>(width & 0xFF);
  header[5] = static_cast<uint8_t>(width >> 8);
  header[6] = static_cast<uint8_t>(height & 0xFF);
  header[7] = static_cast<uint8_t>(height >> 8);
  for (int i = 0; i < 4; ++i) header[8 + i] = static_cast<uint8_t>(bodyBytes >> (8 * i));
  for (int i = 12; i < 20; ++i) header[i] = 0xFF;  // no sub-image: two offsets of FFFFFFFF
  header[24] = 0x01;                                // pixel format: 24-bit packed
  header[25] = static_cast<uint8_t>(compression);
  header[26] = 0x01;  // byte order
  header[29] = 0x01;  // "left image" (TI's splash.c sets it on every image)
  return header;
}

std::vector<uint8_t> encodePatternImage(std::span<const uint8_t> rgb, int width, int height) {
  const std::vector<uint8_t> body = erleEncode(rgb, width, height);
  const auto header = patternImageHeader(width, height, static_cast<uint32_t>(body.size()),
                                         ImageCompression::EnhancedRle);
  // Sized once and filled by memcpy: GCC 12 misreads two vector inserts here as an overflow.
  std::vector<uint8_t> image(header.size() + body.size());
  std::memcpy(image.data(), header.data(), header.size());
  std::memcpy(image.data() + header.size(), body.data(), body.size());
  return image;
}

}  // namespace holocast::device
