// DLPC900 command encoders and reply decoders against the byte layouts of TI's DLPC900
// Programmer's Guide (DLPU018J): the read and write examples of Tables 1-5 and 1-7, the
// "Pattern On-The-Fly" example of §5 (its 1A1B, 1A34, 1A31, 1A2A, 1A2B and 1A24 payloads are
// printed there in full), and the field tables of each command; and against TI's own host code
// (DLPC900REF-GUI API.c: LCR_GetVersion, LCR_AddToPatLut, LCR_SendMsg; mainwindow.cpp getStatus),
// whose layouts device/dlpc900.h cites. Then the USB transport's error
// messages (UsbErrors) and `holocast usb send --dry-run` (UsbCli), which opens no device; the
// libusb path itself is tests/test_usb_mock.cpp, under umockdev.
#include <gtest/gtest.h>
#include <libusb-1.0/libusb.h>
#include <stb_image_write.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <utility>
#include <vector>

#include "holocast/device/dlpc900.h"
#include "holocast/device/usb.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"

namespace dlpc = holocast::device::dlpc900;
using Bytes = std::vector<uint8_t>;

namespace {

Bytes stream(const std::vector<dlpc::Report>& reports) {
  Bytes out;
  for (const auto& r : reports) out.insert(out.end(), r.begin(), r.end());
  return out;
}

Bytes head(const dlpc::Report& r, size_t n) { return Bytes(r.begin(), r.begin() + n); }

bool zerosFrom(const dlpc::Report& r, size_t from) {
  for (size_t i = from; i < r.size(); ++i)
    if (r[i] != 0) return false;
  return true;
}

}  // namespace

TEST(Dlpc900Encode, ReadExampleOfTable1_5) {
  // Read the curtain colour (USB command 0x1100), sequence 0x11: C0 11 02 00 00 11.
  const auto reports = dlpc::toReports(dlpc::readCommand(0x1100, 0x11));
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(head(reports[0], 6), (Bytes{0xC0, 0x11, 0x02, 0x00, 0x00, 0x11}));
  EXPECT_TRUE(zerosFrom(reports[0], 6));
}

TEST(Dlpc900Encode, WriteExampleOfTable1_7) {
  // Curtain colour 511 on each colour, no reply: 00 12 08 00 00 11 FF 01 FF 01 FF 01.
  dlpc::Message m;
  m.command = 0x1100;
  m.sequence = 0x12;
  m.data = {0xFF, 0x01, 0xFF, 0x01, 0xFF, 0x01};
  const auto reports = dlpc::toReports(m);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(head(reports[0], 12),
            (Bytes{0x00, 0x12, 0x08, 0x00, 0x00, 0x11, 0xFF, 0x01, 0xFF, 0x01, 0xFF, 0x01}));
  EXPECT_TRUE(zerosFrom(reports[0], 12));
}

TEST(Dlpc900Encode, FlagsSayReadWriteAndReply) {
  EXPECT_EQ(dlpc::toReports(dlpc::readFirmwareVersion(7))[0][0], 0xC0);
  EXPECT_EQ(dlpc::toReports(dlpc::setPowerMode(dlpc::PowerMode::Standby, 7))[0][0], 0x40);
  EXPECT_EQ(dlpc::toReports(dlpc::setPowerMode(dlpc::PowerMode::Standby, 7, false))[0][0], 0x00);
  EXPECT_EQ(dlpc::toReports(dlpc::readFirmwareVersion(0xA5))[0][1], 0xA5);
}

TEST(Dlpc900Encode, CommandGoesLeastSignificantByteFirst) {
  EXPECT_EQ(head(dlpc::toReports(dlpc::readFirmwareVersion(0))[0], 6),
            (Bytes{0xC0, 0x00, 0x02, 0x00, 0x05, 0x02}));
  EXPECT_EQ(head(dlpc::toReports(dlpc::readHardwareStatus(1))[0], 6),
            (Bytes{0xC0, 0x01, 0x02, 0x00, 0x0A, 0x1A}));
  EXPECT_EQ(head(dlpc::toReports(dlpc::readSystemStatus(2))[0], 6),
            (Bytes{0xC0, 0x02, 0x02, 0x00, 0x0B, 0x1A}));
  EXPECT_EQ(head(dlpc::toReports(dlpc::readMainStatus(3))[0], 6),
            (Bytes{0xC0, 0x03, 0x02, 0x00, 0x0C, 0x1A}));
}

TEST(Dlpc900Encode, PowerAndModeAndStartStop) {
  EXPECT_EQ(head(dlpc::toReports(dlpc::setPowerMode(dlpc::PowerMode::Reset, 4))[0], 7),
            (Bytes{0x40, 0x04, 0x03, 0x00, 0x00, 0x02, 0x02}));
  EXPECT_EQ(dlpc::setPowerMode(dlpc::PowerMode::Normal, 0).data, Bytes{0x00});
  EXPECT_EQ(dlpc::setPowerMode(dlpc::PowerMode::Standby, 0).data, Bytes{0x01});
  // §5 step 1: 1A1B 03; step 19: 1A24 02.
  EXPECT_EQ(head(dlpc::toReports(dlpc::setDisplayMode(dlpc::DisplayMode::OnTheFly, 9))[0], 7),
            (Bytes{0x40, 0x09, 0x03, 0x00, 0x1B, 0x1A, 0x03}));
  EXPECT_EQ(dlpc::setDisplayMode(dlpc::DisplayMode::Video, 0).data, Bytes{0});
  EXPECT_EQ(dlpc::setDisplayMode(dlpc::DisplayMode::Pattern, 0).data, Bytes{1});
  EXPECT_EQ(dlpc::setDisplayMode(dlpc::DisplayMode::VideoPattern, 0).data, Bytes{2});
  EXPECT_EQ(head(dlpc::toReports(dlpc::patternStartStop(dlpc::PatternAction::Start, 1))[0], 7),
            (Bytes{0x40, 0x01, 0x03, 0x00, 0x24, 0x1A, 0x02}));
  EXPECT_EQ(dlpc::patternStartStop(dlpc::PatternAction::Stop, 0).data, Bytes{0});
  EXPECT_EQ(dlpc::patternStartStop(dlpc::PatternAction::Pause, 0).data, Bytes{1});
}

TEST(Dlpc900Encode, PatternDefinitionsOfTheGuidesOnTheFlyExample) {
  // §5 step 2: pattern 0, 200 µs, red, 1-bit: 00 00 C8 00 00 11 00 00 00 00 00 00.
  dlpc::PatternEntry red;
  red.patternIndex = 0;
  red.exposureMicroseconds = 200;
  red.bitDepth = 1;
  red.leds = 0b001;
  const auto m0 = dlpc::definePattern(red, 0);
  EXPECT_EQ(m0.command, 0x1A34);
  EXPECT_EQ(m0.data, (Bytes{0x00, 0x00, 0xC8, 0x00, 0x00, 0x11, 0, 0, 0, 0, 0x00, 0x00}));
  // §5 step 3: pattern 1, 400 µs, green, 2-bit at bit 1 of image 0:
  // 01 00 90 01 00 23 00 00 00 00 00 08.
  dlpc::PatternEntry green;
  green.patternIndex = 1;
  green.exposureMicroseconds = 400;
  green.bitDepth = 2;
  green.leds = 0b010;
  green.bitPosition = 1;
  EXPECT_EQ(dlpc::definePattern(green, 0).data,
            (Bytes{0x01, 0x00, 0x90, 0x01, 0x00, 0x23, 0, 0, 0, 0, 0x00, 0x08}));
  // The whole first report: 40 SS 0E 00 34 1A + the 12 bytes.
  const auto reports = dlpc::toReports(m0);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(head(reports[0], 6), (Bytes{0x40, 0x00, 0x0E, 0x00, 0x34, 0x1A}));
  EXPECT_TRUE(zerosFrom(reports[0], 18));
}

TEST(Dlpc900Encode, PatternDefinitionFieldsSitAtTheirBits) {
  dlpc::PatternEntry e;
  e.patternIndex = 0x1234;
  e.exposureMicroseconds = 0xABCDEF;
  e.clearAfterExposure = false;
  e.bitDepth = 8;
  e.leds = 0b111;
  e.waitForTrigger = true;
  e.darkMicroseconds = 0x010203;
  e.disableTrigger2 = true;
  e.imageIndex = 0x7FF;
  e.bitPosition = 23;
  // byte 5: bit 7 trigger, 6:4 white (7), 3:1 depth-1 (7), bit 0 clear (0) = 0xFE.
  // 11:10: 23 << 11 | 0x7FF = 0xBFFF.
  EXPECT_EQ(dlpc::packPatternEntry(e),
            (std::array<uint8_t, 12>{0x34, 0x12, 0xEF, 0xCD, 0xAB, 0xFE, 0x03, 0x02, 0x01, 0x01,
                                     0xFF, 0xBF}));
  // Bit depth 16: byte 5 holds 8 - 1 and byte 9 bit 1 adds the extended 8 (firmware 6+).
  e.bitDepth = 16;
  e.disableTrigger2 = false;
  const auto packed = dlpc::packPatternEntry(e);
  EXPECT_EQ((packed[5] >> 1) & 7, 7);
  EXPECT_EQ(packed[9], 0x02);
  e.bitDepth = 9;
  EXPECT_EQ((dlpc::packPatternEntry(e)[5] >> 1) & 7, 0);
  EXPECT_EQ(dlpc::packPatternEntry(e)[9], 0x02);
}

TEST(Dlpc900Encode, OutOfRangeFieldsAreUsageErrors) {
  auto expectUsage = [](auto&& f) {
    try {
      f();
      ADD_FAILURE() << "no error";
    } catch (const holocast::Error& e) {
      EXPECT_EQ(e.kind(), holocast::ErrorKind::Usage) << e.what();
      EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
  };
  dlpc::PatternEntry e;
  e.exposureMicroseconds = 1u << 24;
  expectUsage([&] { dlpc::packPatternEntry(e); });
  e = {};
  e.darkMicroseconds = 1u << 24;
  expectUsage([&] { dlpc::packPatternEntry(e); });
  e = {};
  e.bitPosition = 24;
  expectUsage([&] { dlpc::packPatternEntry(e); });
  e = {};
  e.bitDepth = 0;
  expectUsage([&] { dlpc::packPatternEntry(e); });
  e.bitDepth = 17;
  expectUsage([&] { dlpc::packPatternEntry(e); });
  e = {};
  e.imageIndex = 0x800;
  expectUsage([&] { dlpc::packPatternEntry(e); });
  expectUsage([&] { dlpc::configurePatternLut(0, 0, 0); });
  expectUsage([&] { dlpc::initPatternBmpLoad(32, 100, 0); });
  expectUsage([&] { dlpc::patternBmpLoad(Bytes(505, 0), 0); });
  expectUsage([&] { dlpc::patternBmpLoad(Bytes{}, 0); });
}

TEST(Dlpc900Encode, LutConfigurationAndBmpInitOfTheGuidesExample) {
  // §5 step 4: 1A31 02 00 00 00 00 00 (two entries, repeat); step 5: 1A2A 00 00 A9 17 00 00
  // (image 0 of 6009 + 48 = 6057 bytes).
  const auto lut = dlpc::configurePatternLut(2, 0, 0);
  EXPECT_EQ(lut.command, 0x1A31);
  EXPECT_EQ(lut.data, (Bytes{0x02, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(dlpc::configurePatternLut(400, 0x01020304, 0).data,
            (Bytes{0x90, 0x01, 0x04, 0x03, 0x02, 0x01}));
  const auto init = dlpc::initPatternBmpLoad(0, 6057, 0);
  EXPECT_EQ(init.command, 0x1A2A);
  EXPECT_EQ(init.data, (Bytes{0x00, 0x00, 0xA9, 0x17, 0x00, 0x00}));
  EXPECT_EQ(dlpc::initPatternBmpLoad(17, 6057, 0, true).command, 0x1A2C);
  EXPECT_EQ(dlpc::initPatternBmpLoad(17, 6057, 0).data[0], 17);
}

TEST(Dlpc900Encode, FullBmpChunkFillsEightReportsExactly) {
  // 1A2B with 504 bytes: payload 2 + 2 + 504 = 508 (FC 01), 4 + 508 = 512 bytes = 8 reports;
  // the first carries the header, the command, F8 01 and 56 data bytes, the others 64 each.
  // Flags 00: no reply requested, as TI's LCR_SendMsg sends every 1A2B.
  Bytes chunk(504);
  std::iota(chunk.begin(), chunk.end(), uint8_t{1});
  const auto m = dlpc::patternBmpLoad(chunk, 0x33);
  const auto reports = dlpc::toReports(m);
  ASSERT_EQ(reports.size(), 8u);
  EXPECT_EQ(head(reports[0], 8), (Bytes{0x00, 0x33, 0xFC, 0x01, 0x2B, 0x1A, 0xF8, 0x01}));
  EXPECT_EQ(dlpc::toReports(dlpc::patternBmpLoad(chunk, 0, false, true))[0][0], 0x40);
  EXPECT_EQ(reports[0][8], chunk[0]);
  EXPECT_EQ(reports[0][63], chunk[55]);
  EXPECT_EQ(reports[1][0], chunk[56]);  // continuation: data only, no header
  EXPECT_EQ(reports[7][63], chunk[503]);
  const Bytes all = stream(reports);
  EXPECT_EQ(Bytes(all.begin() + 8, all.end()), chunk);
}

TEST(Dlpc900Encode, ShortContinuationIsZeroPadded) {
  // 100 data bytes: 4 + 2 + 100 = 106 bytes, 2 reports, the second padded with zeros.
  dlpc::Message m;
  m.command = 0x1A2B;
  m.data.assign(100, 0xEE);
  const auto reports = dlpc::toReports(m);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(head(reports[0], 4), (Bytes{0x00, 0x00, 102, 0x00}));
  EXPECT_EQ(reports[1][106 - 64 - 1], 0xEE);
  EXPECT_TRUE(zerosFrom(reports[1], 106 - 64));
  // 58 data bytes fill one report; 59 need a second.
  m.data.assign(58, 1);
  EXPECT_EQ(dlpc::toReports(m).size(), 1u);
  m.data.assign(59, 1);
  EXPECT_EQ(dlpc::toReports(m).size(), 2u);
  EXPECT_EQ(dlpc::toReports(m)[1][0], 1);
}

TEST(Dlpc900Encode, MessageBeyondTheCommandBufferIsRefused) {
  dlpc::Message m;
  m.command = 0x1A2B;
  m.data.assign(506, 0);
  EXPECT_EQ(dlpc::toReports(m).size(), 8u);
  m.data.assign(507, 0);
  EXPECT_THROW(dlpc::toReports(m), holocast::Error);
}

TEST(Dlpc900Encode, UploadSplitsTheImageAsTheGuidesExample) {
  // 6057 bytes: 1A2A, then 12 chunks of 504 (F8 01) and a last one of 9 (09 00), as §5's
  // steps 5-18.
  Bytes image(6057);
  for (size_t i = 0; i < image.size(); ++i) image[i] = static_cast<uint8_t>(i * 7 + 3);
  const auto messages = dlpc::uploadPatternImage(0, image, 250);
  ASSERT_EQ(messages.size(), 14u);
  EXPECT_EQ(messages[0].command, 0x1A2A);
  EXPECT_EQ(messages[0].data, (Bytes{0x00, 0x00, 0xA9, 0x17, 0x00, 0x00}));
  EXPECT_TRUE(messages[0].replyRequested);
  Bytes joined;
  for (size_t i = 1; i < messages.size(); ++i) {
    EXPECT_EQ(messages[i].command, 0x1A2B);
    EXPECT_FALSE(messages[i].replyRequested);  // TI's LCR_SendMsg: no read back for 1A2B
    EXPECT_EQ(messages[i].sequence, static_cast<uint8_t>(250 + i));  // wraps past 255
    const size_t n = messages[i].data[0] | (messages[i].data[1] << 8);
    EXPECT_EQ(n, i < 13 ? 504u : 9u);
    EXPECT_EQ(messages[i].data.size(), n + 2);
    joined.insert(joined.end(), messages[i].data.begin() + 2, messages[i].data.end());
  }
  EXPECT_EQ(joined, image);
}

TEST(Dlpc900Reply, DecodesHeaderAndDataAcrossReports) {
  Bytes bytes(128, 0);
  bytes[0] = 0xC0;
  bytes[1] = 0x42;
  bytes[2] = 100;
  for (int i = 0; i < 100; ++i) bytes[4 + i] = static_cast<uint8_t>(i);
  dlpc::Report first{};
  std::copy(bytes.begin(), bytes.begin() + 64, first.begin());
  EXPECT_EQ(dlpc::replyReportCount(first), 2u);
  const auto reply = dlpc::decodeReply(bytes);
  EXPECT_EQ(reply.sequence, 0x42);
  EXPECT_FALSE(reply.error);
  ASSERT_EQ(reply.data.size(), 100u);
  EXPECT_EQ(reply.data[99], 99);
  // Only the first report: a short reply.
  EXPECT_THROW(dlpc::decodeReply(std::span<const uint8_t>(bytes).first(64)), holocast::Error);
  EXPECT_THROW(dlpc::decodeReply(std::span<const uint8_t>(bytes).first(3)), holocast::Error);
  bytes[0] = 0xE0;  // bit 5: error
  EXPECT_TRUE(dlpc::decodeReply(bytes).error);
  first[2] = 60;
  EXPECT_EQ(dlpc::replyReportCount(first), 1u);
  first[2] = 61;
  EXPECT_EQ(dlpc::replyReportCount(first), 2u);
}

TEST(Dlpc900Reply, FirmwareVersionWords) {
  // TI's LCR_GetVersion: four LSB-first words; bits 31:24 major, 23:16 minor, 15:0 patch.
  dlpc::Reply reply;
  reply.data = {0x03, 0x00, 0x01, 0x06,  0x10, 0x01, 0x02, 0x04,
                0x00, 0x00, 0x00, 0x01,  0x02, 0x00, 0x05, 0x00};
  const auto v = dlpc::decodeFirmwareVersion(reply);
  EXPECT_EQ(v.application.text(), "6.1.3");
  EXPECT_EQ(v.api.text(), "4.2.272");
  EXPECT_EQ(v.softwareConfig.text(), "1.0.0");
  EXPECT_EQ(v.sequencerConfig.text(), "0.5.2");
  reply.data.resize(15);
  EXPECT_THROW(dlpc::decodeFirmwareVersion(reply), holocast::Error);
}

TEST(Dlpc900Reply, HardwareStatusBitsOfItsTable) {
  dlpc::Reply reply;
  reply.data = {0x01};
  EXPECT_EQ(dlpc::decodeHardwareStatus(reply).text(), "initialized");
  reply.data = {0xC2};
  const auto s = dlpc::decodeHardwareStatus(reply);
  EXPECT_FALSE(s.initialized());
  EXPECT_TRUE(s.incompatibleControllerOrDmd());
  EXPECT_TRUE(s.sequencerAbort());
  EXPECT_TRUE(s.sequencerError());
  EXPECT_FALSE(s.forcedSwapError());
  reply.data = {0x1D};  // bits 0, 2, 3, 4 (TI's getStatus: init, DRC error, forced swap, slave)
  EXPECT_EQ(dlpc::decodeHardwareStatus(reply).text(),
            "initialized, DMD reset controller error, forced swap error, secondary controller "
            "present");
  reply.data.clear();
  EXPECT_THROW(dlpc::decodeHardwareStatus(reply), holocast::Error);
}

TEST(Dlpc900Reply, SystemStatusBitZeroIsTheMemoryTest) {
  dlpc::Reply reply;
  reply.data = {0x01};
  EXPECT_TRUE(dlpc::decodeSystemStatus(reply).memoryTestPassed());
  EXPECT_EQ(dlpc::decodeSystemStatus(reply).text(), "internal memory test passed");
  reply.data = {0xFE};  // only bit 0 has a meaning in TI's code
  EXPECT_FALSE(dlpc::decodeSystemStatus(reply).memoryTestPassed());
  EXPECT_EQ(dlpc::decodeSystemStatus(reply).text(), "internal memory test failed");
  EXPECT_EQ(dlpc::decodeSystemStatus(reply).raw, 0xFE);
  reply.data.clear();
  EXPECT_THROW(dlpc::decodeSystemStatus(reply), holocast::Error);
}

TEST(Dlpc900Reply, MainStatusBits) {
  dlpc::Reply reply;
  reply.data = {0x00};
  EXPECT_EQ(dlpc::decodeMainStatus(reply).text(),
            "mirrors not parked, sequencer stopped, video running, external source not locked, "
            "port 1 syncs not valid, port 2 syncs not valid");
  // One bit at a time, in the order of TI's getStatus (0-3) and the guide's table (4, 5).
  const auto only = [&](uint8_t bit) {
    reply.data = {static_cast<uint8_t>(1u << bit)};
    return dlpc::decodeMainStatus(reply);
  };
  EXPECT_TRUE(only(0).mirrorsParked());
  EXPECT_FALSE(only(0).sequencerRunning());
  EXPECT_TRUE(only(1).sequencerRunning());
  EXPECT_FALSE(only(1).mirrorsParked());
  EXPECT_TRUE(only(2).videoFrozen());
  EXPECT_FALSE(only(2).sourceLocked());
  EXPECT_TRUE(only(3).sourceLocked());
  EXPECT_FALSE(only(3).videoFrozen());
  EXPECT_TRUE(only(4).port1SyncsValid());
  EXPECT_FALSE(only(4).port2SyncsValid());
  EXPECT_TRUE(only(5).port2SyncsValid());
  EXPECT_FALSE(only(5).port1SyncsValid());
  reply.data = {0x3F, 0x99};  // only the first byte counts
  const auto all = dlpc::decodeMainStatus(reply);
  EXPECT_EQ(all.raw, 0x3F);
  EXPECT_EQ(all.text(),
            "mirrors parked, sequencer running, video frozen, external source locked, "
            "port 1 syncs valid, port 2 syncs valid");
  reply.data = {0xC2};
  EXPECT_EQ(dlpc::decodeMainStatus(reply).text(),
            "mirrors not parked, sequencer running, video running, external source not locked, "
            "port 1 syncs not valid, port 2 syncs not valid, reserved bits 0xc0 set");
  reply.data.clear();
  try {
    dlpc::decodeMainStatus(reply);
    ADD_FAILURE() << "no error";
  } catch (const holocast::Error& e) {
    EXPECT_EQ(e.kind(), holocast::ErrorKind::Device);
    EXPECT_NE(std::string(e.what()).find("Main Status"), std::string::npos) << e.what();
  }
}

TEST(Dlpc900Encode, HexIsOneSpaceSeparatedLowercasePairs) {
  const Bytes b{0x00, 0xC0, 0x1A, 0xFF};
  EXPECT_EQ(dlpc::toHex(b), "00 c0 1a ff");
  EXPECT_EQ(dlpc::toHex(Bytes{}), "");
}

// --- the transport's error messages and the command line's dry run --------------------------

namespace {

holocast::device::UsbDeviceInfo dlpc900At(int bus, int address) {
  holocast::device::UsbDeviceInfo info;
  info.bus = bus;
  info.address = address;
  info.vendorId = 0x0451;
  info.productId = 0xC900;
  return info;
}

struct CliResult {
  int status = -1;
  std::string out;
};

CliResult runCli(const std::string& args) {
  CliResult r;
  const std::string command = std::string("'") + HOLOCAST_CLI + "' " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) r.out.append(buffer, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

}  // namespace

TEST(UsbErrors, AccessNamesTheNodeTheUserAndTheUdevRule) {
  const std::string m = holocast::device::usbErrorMessage(LIBUSB_ERROR_ACCESS, "opening it",
                                                          "DLPC900", dlpc900At(1, 5), 0);
  EXPECT_NE(m.find("no permission on /dev/bus/usb/001/005"), std::string::npos) << m;
  EXPECT_NE(m.find("for user "), std::string::npos) << m;
  EXPECT_NE(m.find("udev rule of README.md, section \"USB control (DLPC900)\""),
            std::string::npos)
      << m;
  EXPECT_EQ(m.find('\n'), std::string::npos);
}

TEST(UsbErrors, EachLibusbFaultHasItsOwnMessage) {
  const auto info = dlpc900At(3, 17);
  auto message = [&](int code) {
    return holocast::device::usbErrorMessage(code, "reading the reply to Firmware Version",
                                             "DLPC900", info, 250);
  };
  EXPECT_NE(message(LIBUSB_ERROR_NO_DEVICE).find("/dev/bus/usb/003/017 was unplugged"),
            std::string::npos);
  EXPECT_NE(message(LIBUSB_ERROR_TIMEOUT).find("did not respond within 250 ms"),
            std::string::npos);
  EXPECT_NE(message(LIBUSB_ERROR_PIPE).find("stalled the endpoint"), std::string::npos);
  EXPECT_NE(message(LIBUSB_ERROR_BUSY).find("in use by another program"), std::string::npos);
  EXPECT_NE(message(LIBUSB_ERROR_IO).find("LIBUSB_ERROR_IO"), std::string::npos);
  for (int code : {LIBUSB_ERROR_NO_DEVICE, LIBUSB_ERROR_TIMEOUT, LIBUSB_ERROR_PIPE,
                   LIBUSB_ERROR_IO})
    EXPECT_NE(message(code).find("reading the reply to Firmware Version"), std::string::npos);
}

TEST(UsbErrors, OnlyTheDlpc900IsAKnownDevice) {
  ASSERT_NE(holocast::device::findKnownUsbDevice(0x0451, 0xC900), nullptr);
  EXPECT_STREQ(holocast::device::findKnownUsbDevice(0x0451, 0xC900)->profile, "dlpc900");
  EXPECT_EQ(holocast::device::findKnownUsbDevice(0x0451, 0xC901), nullptr);
}

TEST(UsbCli, DryRunPrintsOneReportALineInHex) {
  const CliResult r = runCli("usb send dlpc900 mode on-the-fly --dry-run");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 1u) << r.out;
  std::string expected = "40 00 03 00 1b 1a 03";
  for (int i = 7; i < 64; ++i) expected += " 00";
  EXPECT_EQ(l[0], expected);
}

TEST(UsbCli, DryRunOfAPatternDefinitionMatchesTheGuide) {
  // §5 step 3 of the guide: 01 00 90 01 00 23 00 00 00 00 00 08.
  const CliResult r = runCli(
      "usb send dlpc900 pattern index=1 exposure=400us bits=2 leds=green bit=1 --dry-run");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.substr(0, 6 * 3 + 12 * 3 - 1),
            "40 00 0e 00 34 1a 01 00 90 01 00 23 00 00 00 00 00 08");
}

TEST(UsbCli, DryRunOfAnUploadSplitsIntoChunksWithRisingSequence) {
  // A 64x64 noise PNG: ERLE barely compresses it, so the image takes several 504-byte chunks.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("holocast-usb-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<uint8_t> rgb(64 * 64 * 3);
  uint32_t x = 7;
  for (auto& b : rgb) b = static_cast<uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  const std::string png = (dir / "noise.png").string();
  ASSERT_TRUE(stbi_write_png(png.c_str(), 64, 64, 3, rgb.data(), 64 * 3));
  const CliResult r = runCli("usb send dlpc900 upload '" + png + "' index=2 --dry-run --json");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto json = nlohmann::json::parse(r.out);
  const auto& messages = json.at("messages");
  ASSERT_GT(messages.size(), 20u);
  EXPECT_EQ(messages[0].at("command"), "0x1a2a");
  for (size_t i = 0; i < messages.size(); ++i) {
    EXPECT_EQ(messages[i].at("sequence"), i % 256);
    if (i > 0) {
      EXPECT_EQ(messages[i].at("command"), "0x1a2b");
    }
  }
  // The 1A2A payload: image index 2, then the size, which the 1A2B chunks add up to. The 1A2A
  // asks for a reply (40), the chunks do not (00), as TI's host sends them.
  const std::string first = messages[0].at("reports")[0];
  EXPECT_EQ(first.substr(0, 6 * 3 + 2), "40 00 08 00 2a 1a 02");
  const std::string chunk = messages[1].at("reports")[0];
  EXPECT_EQ(chunk.substr(0, 2), "00");
  EXPECT_EQ(chunk.substr(12, 5), "2b 1a");
}

TEST(UsbCli, DryRunOfTheStatusReadsIsOneReadReport) {
  const std::pair<const char*, const char*> reads[] = {
      {"main-status", "0c 1a"}, {"system-status", "0b 1a"}, {"hardware-status", "0a 1a"}};
  for (const auto& [command, code] : reads) {
    const CliResult r = runCli(holocast::concat("usb send dlpc900 ", command, " --dry-run"));
    ASSERT_EQ(r.status, 0) << r.out;
    const auto l = lines(r.out);
    ASSERT_EQ(l.size(), 1u) << r.out;
    EXPECT_EQ(l[0].substr(0, 17), holocast::concat("c0 00 02 00 ", code)) << command;
  }
}

TEST(UsbCli, BadCommandsAreUsageErrors) {
  CliResult r = runCli("usb send dlpc900 frobnicate --dry-run");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("unknown command 'frobnicate'"), std::string::npos) << r.out;
  r = runCli("usb send dlpc900 pattern index=0 exposure=200 --dry-run");  // no unit
  EXPECT_EQ(r.status, 2) << r.out;
  r = runCli("usb send dlpc900 pattern index=0 exposure=200us bit=24 --dry-run");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("bit='24'"), std::string::npos) << r.out;
  r = runCli("usb send nosuchthing version --dry-run");
  EXPECT_EQ(r.status, 2) << r.out;
}
