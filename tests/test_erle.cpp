// The DLPC900's enhanced run-length encoding (DLPU018J §2.4.3.2, Table 2-115): exact bytes for
// hand-worked lines, round trips on random and adversarial images, and refusal of malformed
// streams. The guide's own worked ERLE example (a table in §2.4.3.2) was not available as text
// here, so it is not reproduced; the hand-worked cases below follow Table 2-115's codes, which
// TI's compress.c (RLE_CompressBMPSpl / RLE_DecompressBMPSpl) writes and reads the same way.
// The image header is TI's SPL_Header_t (splash.c).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "holocast/device/erle.h"
#include "holocast/cgh/error.h"

namespace dev = holocast::device;
using Bytes = std::vector<uint8_t>;

namespace {

struct Px {
  uint8_t a, b, c;
};

Bytes image(const std::vector<Px>& pixels) {
  Bytes out;
  for (const Px& p : pixels) out.insert(out.end(), {p.a, p.b, p.c});
  return out;
}

void expectRoundTrip(const Bytes& rgb, int w, int h) {
  const Bytes encoded = dev::erleEncode(rgb, w, h);
  ASSERT_EQ(dev::erleDecode(encoded, w, h), rgb) << w << "x" << h;
}

const Px A{1, 2, 3}, B{4, 5, 6}, C{7, 8, 9}, D{10, 11, 12};

}  // namespace

TEST(Erle, HandWorkedLineUsesRepeatLiteralAndEndCodes) {
  // A A A B C D D: 03 A | 00 02 B C | 02 D | 00 00 (end of line) | 00 01 00 (end of image).
  const Bytes rgb = image({A, A, A, B, C, D, D});
  const Bytes expected{0x03, 1, 2, 3, 0x00, 0x02, 4, 5, 6, 7, 8, 9, 0x02, 10, 11, 12,
                       0x00, 0x00, 0x00, 0x01, 0x00};
  EXPECT_EQ(dev::erleEncode(rgb, 7, 1), expected);
  EXPECT_EQ(dev::erleDecode(expected, 7, 1), rgb);
}

TEST(Erle, SecondLineCopiesFromTheLineAbove) {
  // Line 0: A B C; line 1: A B D -> copy 2 from above (00 01 02), then D as a lone pixel
  // (01 D: a single uncompressed pixel cannot use 00 01, which is the copy code).
  const Bytes rgb = image({A, B, C, A, B, D});
  const Bytes expected{0x00, 0x03, 1, 2, 3, 4, 5, 6, 7, 8, 9, 0x00, 0x00,
                       0x00, 0x01, 0x02, 0x01, 10, 11, 12, 0x00, 0x00, 0x00, 0x01, 0x00};
  EXPECT_EQ(dev::erleEncode(rgb, 3, 2), expected);
  EXPECT_EQ(dev::erleDecode(expected, 3, 2), rgb);
}

TEST(Erle, AllSameImageIsOneRepeatThenCopies) {
  const Bytes rgb = image(std::vector<Px>(6, A));
  EXPECT_EQ(dev::erleEncode(rgb, 3, 2),
            (Bytes{0x03, 1, 2, 3, 0x00, 0x00, 0x00, 0x01, 0x03, 0x00, 0x00, 0x00, 0x01, 0x00}));
  // 1920x1080 of one colour: 80 0F (1920) A, then 1079 lines of 00 01 80 0F + end of line.
  const Bytes big = image(std::vector<Px>(1920 * 1080, B));
  const Bytes encoded = dev::erleEncode(big, 1920, 1080);
  EXPECT_EQ(encoded.size(), (2 + 3 + 2) + 1079 * (4 + 2) + 3u);
  EXPECT_EQ(Bytes(encoded.begin(), encoded.begin() + 5), (Bytes{0x80, 0x0F, 4, 5, 6}));
  EXPECT_EQ(Bytes(encoded.begin() + 7, encoded.begin() + 11), (Bytes{0x00, 0x01, 0x80, 0x0F}));
  EXPECT_EQ(dev::erleDecode(encoded, 1920, 1080), big);
}

TEST(Erle, CountsOf128AndMoreTakeTwoBytes) {
  auto runBytes = [](int n) {
    const Bytes e = dev::erleEncode(image(std::vector<Px>(static_cast<size_t>(n), C)), n, 1);
    return Bytes(e.begin(), e.end() - 5);  // without end of line and end of image
  };
  EXPECT_EQ(runBytes(127), (Bytes{0x7F, 7, 8, 9}));
  EXPECT_EQ(runBytes(128), (Bytes{0x80, 0x01, 7, 8, 9}));
  EXPECT_EQ(runBytes(200), (Bytes{0xC8, 0x01, 7, 8, 9}));
  EXPECT_EQ(runBytes(32767), (Bytes{0xFF, 0xFF, 7, 8, 9}));
  // Past 32767 the run is split: 32767 + 7233 (7233 = 56·128 + 65: C1 38).
  EXPECT_EQ(runBytes(40000), (Bytes{0xFF, 0xFF, 7, 8, 9, 0xC1, 0x38, 7, 8, 9}));
}

TEST(Erle, LongRunsAndCopiesRoundTrip) {
  for (int w : {127, 128, 129, 255, 256, 32767, 32768, 40000, 70000}) {
    std::vector<Px> px(static_cast<size_t>(w) * 3, D);
    px[static_cast<size_t>(w) / 2] = A;  // a lone pixel in the middle of line 0
    expectRoundTrip(image(px), w, 3);
  }
}

TEST(Erle, AlternatingPixelsAreOneUncompressedSpan) {
  std::vector<Px> px;
  for (int i = 0; i < 300; ++i) px.push_back(i % 2 ? A : B);
  const Bytes rgb = image(px);
  const Bytes encoded = dev::erleEncode(rgb, 300, 1);
  // 00 AC 02 (300) + 900 pixel bytes + 00 00 + 00 01 00.
  EXPECT_EQ(encoded.size(), 3 + 900 + 2 + 3u);
  EXPECT_EQ(Bytes(encoded.begin(), encoded.begin() + 3), (Bytes{0x00, 0xAC, 0x02}));
  EXPECT_EQ(dev::erleDecode(encoded, 300, 1), rgb);
  // A checkerboard: no line copies the one above, every line is one uncompressed span.
  std::vector<Px> board;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 9; ++x) board.push_back((x + y) % 2 ? A : B);
  expectRoundTrip(image(board), 9, 8);
}

TEST(Erle, WidthOneAndSinglePixelImages) {
  expectRoundTrip(image({A}), 1, 1);
  EXPECT_EQ(dev::erleEncode(image({A}), 1, 1),
            (Bytes{0x01, 1, 2, 3, 0x00, 0x00, 0x00, 0x01, 0x00}));
  expectRoundTrip(image({A, A, B, C, C, A, D}), 1, 7);
  expectRoundTrip(image({A, B, C, D}), 4, 1);
}

TEST(Erle, RepeatedLinesAreCopies) {
  std::vector<Px> line;
  for (int x = 0; x < 50; ++x) line.push_back(x % 3 == 0 ? A : (x % 3 == 1 ? B : C));
  std::vector<Px> px;
  for (int y = 0; y < 20; ++y) px.insert(px.end(), line.begin(), line.end());
  const Bytes encoded = dev::erleEncode(image(px), 50, 20);
  // line 0: 00 32 + 150 bytes + 00 00; lines 1..19: 00 01 32 00 00; end of image.
  EXPECT_EQ(encoded.size(), (2 + 150 + 2) + 19 * 5 + 3u);
  EXPECT_EQ(dev::erleDecode(encoded, 50, 20), image(px));
}

TEST(Erle, RandomImagesRoundTrip) {
  std::mt19937 rng(20261213);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 70), h = 1 + static_cast<int>(rng() % 12);
    // Small palettes make runs and copies; palette 0 means fully random bytes.
    const int palette = static_cast<int>(rng() % 5);
    const double copyChance = (rng() % 3) * 0.4;
    Bytes rgb(static_cast<size_t>(3 * w * h));
    std::uniform_real_distribution<double> unit(0, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        uint8_t* p = &rgb[3 * static_cast<size_t>(y * w + x)];
        if (y > 0 && unit(rng) < copyChance) {
          std::copy(p - 3 * w, p - 3 * w + 3, p);
        } else if (palette == 0) {
          for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(rng());
        } else {
          const uint8_t v = static_cast<uint8_t>(rng() % static_cast<unsigned>(palette));
          p[0] = v;
          p[1] = 0;
          p[2] = static_cast<uint8_t>(v * 3);
        }
      }
    expectRoundTrip(rgb, w, h);
  }
  // A full-size binary pattern (1920x1080, bit 0 random): the size the DLP6500 takes.
  Bytes big(3 * 1920 * 1080, 0);
  for (size_t i = 2; i < big.size(); i += 3) big[i] = (rng() % 16 == 0) ? 1 : 0;
  expectRoundTrip(big, 1920, 1080);
}

TEST(Erle, DecodeRefusesMalformedStreams) {
  auto expectInput = [](const Bytes& stream, int w, int h, const char* what) {
    try {
      dev::erleDecode(stream, w, h);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const holocast::Error& e) {
      EXPECT_EQ(e.kind(), holocast::ErrorKind::Input) << e.what();
      EXPECT_NE(std::string(e.what()).find("ERLE stream, byte"), std::string::npos) << e.what();
    }
  };
  const Bytes good = dev::erleEncode(image({A, B, C}), 3, 1);
  for (size_t n = 0; n < good.size(); ++n)
    expectInput(Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)), 3, 1,
                "truncated");
  expectInput({0x04, 1, 2, 3, 0x00, 0x00, 0x00, 0x01, 0x00}, 3, 1, "run overruns the line");
  expectInput({0x02, 1, 2, 3, 0x00, 0x00, 0x00, 0x01, 0x00}, 3, 1, "short line");
  expectInput({0x00, 0x01, 0x03, 0x00, 0x00, 0x00, 0x01, 0x00}, 3, 1, "copy on the first line");
  expectInput({0x03, 1, 2, 3, 0x00, 0x00, 0x00, 0x01, 0x00}, 3, 2, "missing line");
  expectInput({0x03, 1, 2, 3, 0x00, 0x00, 0x03, 1, 2, 3, 0x00, 0x00, 0x00, 0x01, 0x00}, 3, 1,
              "extra line");
  expectInput({0x00, 0x03, 1, 2, 3}, 3, 1, "truncated uncompressed span");
  EXPECT_THROW(dev::erleEncode(Bytes(8), 3, 1), holocast::Error);
  EXPECT_THROW(dev::erleEncode(Bytes{}, 0, 1), holocast::Error);
}

TEST(Erle, DecodeTakesTwoByteCountsAndOptionalLastEndOfLine) {
  // Hand-made per Table 2-115: line 0 = 130 x A (82 01 A); line 1 = copy 130 (00 01 82 01);
  // the last end of line left out before end of image.
  const Bytes stream{0x82, 0x01, 1, 2, 3, 0x00, 0x00, 0x00, 0x01, 0x82, 0x01, 0x00, 0x01, 0x00};
  EXPECT_EQ(dev::erleDecode(stream, 130, 2), image(std::vector<Px>(260, A)));
}

TEST(Erle, ImageHeaderMatchesTiSplashHeader) {
  // SPL_Header_t as TI's splash.c (SPL_ConvImageToSplash) fills it, for a 1920x1080 enhanced-RLE
  // image of 0x10f0 body bytes: "Spld", width, height, body size, two FFFFFFFF sub-image
  // offsets, background 0, pixel format 1, compression 2, byte order 1, 00 00, left image 1,
  // zeros. A capture of TI's GUI (E2E thread 599044) shows the same 01 02 01 at bytes 24-26.
  Bytes ti{0x53, 0x70, 0x6c, 0x64, 0x80, 0x07, 0x38, 0x04, 0xf0, 0x10, 0x00, 0x00,
           0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x00, 0x00, 0x00, 0x00,
           0x01, 0x02, 0x01, 0x00, 0x00, 0x01};
  ti.resize(48, 0x00);
  const auto header =
      dev::patternImageHeader(1920, 1080, 0x10f0, dev::ImageCompression::EnhancedRle);
  EXPECT_EQ(Bytes(header.begin(), header.end()), ti);
  EXPECT_EQ(dev::patternImageHeader(2, 3, 0, dev::ImageCompression::Uncompressed)[25], 0);
  EXPECT_EQ(dev::patternImageHeader(2, 3, 0, dev::ImageCompression::Rle)[25], 1);
  EXPECT_THROW(dev::patternImageHeader(0, 1080, 48, dev::ImageCompression::EnhancedRle),
               holocast::Error);
  EXPECT_THROW(dev::patternImageHeader(65536, 1, 48, dev::ImageCompression::EnhancedRle),
               holocast::Error);
}

TEST(Erle, PatternImageIsHeaderThenBodyWithTheBodySize) {
  // Header bytes 8-11 count the body only (TI's Byte_count, "number of bytes starting at
  // data"); the image as a whole, what 1A2A announces, is 48 bytes more.
  const Bytes rgb = image({A, A, B, C});
  const Bytes body = dev::erleEncode(rgb, 2, 2);
  const Bytes full = dev::encodePatternImage(rgb, 2, 2);
  ASSERT_EQ(full.size(), 48 + body.size());
  EXPECT_EQ(Bytes(full.begin() + 48, full.end()), body);
  const uint32_t count = full[8] | (full[9] << 8) | (full[10] << 16) | (full[11] << 24);
  EXPECT_EQ(count, body.size());
  EXPECT_EQ(full[4], 2);
  EXPECT_EQ(full[6], 2);
  EXPECT_EQ(full[24], 1);  // 24-bit packed pixels
  EXPECT_EQ(full[25], 2);  // enhanced RLE
}

TEST(Erle, DecodesTiStyleStreamWithoutEndOfLineCodes) {
  // TI's RLE_CompressBMPSpl writes no 00 00 between lines (its decoder does not need them):
  // line 0 = A B C (00 03 + 3 pixels), line 1 = copy 2 + D (00 01 02, 01 D), end of image.
  const Bytes stream{0x00, 0x03, 1, 2, 3, 4, 5, 6, 7, 8, 9,
                     0x00, 0x01, 0x02, 0x01, 10, 11, 12, 0x00, 0x01, 0x00};
  EXPECT_EQ(dev::erleDecode(stream, 3, 2), image({A, B, C, A, B, D}));
}
