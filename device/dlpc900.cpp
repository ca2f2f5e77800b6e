// DLPC900 command encoders and reply decoders; the layouts are cited in dlpc900.h, per command.
#include "holocast/device/dlpc900.h"

#include <algorithm>
#include <cstdio>

#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"

namespace holocast::device::dlpc900 {

namespace {

void putLe16(std::vector<uint8_t>& out, uint32_t value) {
  out.push_back(static_cast<uint8_t>(value & 0xFF));
  out.push_back(static_cast<uint8_t>((value >> 8) & 0xFF));
}
void putLe24(std::vector<uint8_t>& out, uint32_t value) {
  putLe16(out, value & 0xFFFF);
  out.push_back(static_cast<uint8_t>((value >> 16) & 0xFF));
}
void putLe32(std::vector<uint8_t>& out, uint32_t value) {
  putLe16(out, value & 0xFFFF);
  putLe16(out, value >> 16);
}

void checkRange(const char* field, uint64_t value, uint64_t low, uint64_t high) {
  if (value < low || value > high)
    throw Error(ErrorKind::Usage, concat("DLPC900 ", field, " ", std::to_string(value),
                                      " is out of range ", std::to_string(low), "..",
                                      std::to_string(high)));
}

Message write(uint16_t command, std::vector<uint8_t> data, uint8_t sequence, bool reply) {
  Message m;
  m.read = false;
  m.replyRequested = reply;
  m.sequence = sequence;
  m.command = command;
  m.data = std::move(data);
  return m;
}

std::string hex4(uint16_t value) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", value);
  return text;
}

}  // namespace

std::string commandName(uint16_t command) {
  switch (command) {
    case kReadErrorCode: return "Read Error Code";
    case kPowerMode: return "Power Mode";
    case kFirmwareVersion: return "Firmware Version";
    case kHardwareStatus: return "Hardware Status";
    case kSystemStatus: return "System Status";
    case kMainStatus: return "Main Status";
    case kDisplayMode: return "Display Mode Selection";
    case kPatternStartStop: return "Pattern Display Start/Stop";
    case kInitPatternBmpLoad: return "Initialize Pattern BMP Load";
    case kInitPatternBmpLoadSecondary: return "Initialize Pattern BMP Load (secondary)";
    case kPatternBmpLoad: return "Pattern BMP Load";
    case kPatternBmpLoadSecondary: return "Pattern BMP Load (secondary)";
    case kPatternLutConfiguration: return "Pattern Display LUT Configuration";
    case kPatternLutDefinition: return "Pattern Display LUT Definition";
    default: return concat("command ", hex4(command));
  }
}

std::vector<Report> toReports(const Message& message) {
  const size_t payload = 2 + message.data.size();
  if (payload > kMaxPayloadBytes)
    throw Error(ErrorKind::Usage,
                concat("DLPC900 ", commandName(message.command), ": ",
                    std::to_string(message.data.size()),
                    " data bytes exceed the controller's 512-byte command buffer (at most ",
                    std::to_string(kMaxPayloadBytes - 2), ")"));
  // The header and the payload as one stream, then cut every 64 bytes.
  std::vector<uint8_t> stream;
  stream.reserve(kHeaderBytes + payload);
  uint8_t flags = 0;
  if (message.read) flags |= 0x80;
  if (message.replyRequested) flags |= 0x40;
  stream.push_back(flags);
  stream.push_back(message.sequence);
  putLe16(stream, static_cast<uint32_t>(payload));
  putLe16(stream, message.command);
  stream.insert(stream.end(), message.data.begin(), message.data.end());
  std::vector<Report> reports((stream.size() + kReportBytes - 1) / kReportBytes);
  for (size_t i = 0; i < reports.size(); ++i) {
    reports[i].fill(0);
    const size_t begin = i * kReportBytes;
    const size_t end = std::min(stream.size(), begin + kReportBytes);
    std::copy(stream.begin() + static_cast<std::ptrdiff_t>(begin),
              stream.begin() + static_cast<std::ptrdiff_t>(end), reports[i].begin());
  }
  return reports;
}

Message readCommand(uint16_t command, uint8_t sequence) {
  Message m;
  m.read = true;
  m.replyRequested = true;
  m.sequence = sequence;
  m.command = command;
  return m;
}
Message readFirmwareVersion(uint8_t sequence) { return readCommand(kFirmwareVersion, sequence); }
Message readHardwareStatus(uint8_t sequence) { return readCommand(kHardwareStatus, sequence); }
Message readSystemStatus(uint8_t sequence) { return readCommand(kSystemStatus, sequence); }
Message readMainStatus(uint8_t sequence) { return readCommand(kMainStatus, sequence); }

Message setPowerMode(PowerMode mode, uint8_t sequence, bool replyRequested) {
  return write(kPowerMode, {static_cast<uint8_t>(mode)}, sequence, replyRequested);
}

Message setDisplayMode(DisplayMode mode, uint8_t sequence, bool replyRequested) {
  return write(kDisplayMode, {static_cast<uint8_t>(mode)}, sequence, replyRequested);
}

Message patternStartStop(PatternAction action, uint8_t sequence, bool replyRequested) {
  return write(kPatternStartStop, {static_cast<uint8_t>(action)}, sequence, replyRequested);
}

std::array<uint8_t, 12> packPatternEntry(const PatternEntry& e) {
  checkRange("exposure (us)", e.exposureMicroseconds, 0, 0xFFFFFF);
  checkRange("dark time (us)", e.darkMicroseconds, 0, 0xFFFFFF);
  checkRange("bit depth", static_cast<uint64_t>(std::max(e.bitDepth, 0)), 1, 16);
  checkRange("LED select", e.leds, 0, 7);
  checkRange("image pattern index", e.imageIndex, 0, 0x7FF);
  checkRange("bit position", e.bitPosition, 0, 23);
  std::vector<uint8_t> out;
  out.reserve(12);
  putLe16(out, e.patternIndex);
  putLe24(out, e.exposureMicroseconds);
  // Bit depths 9..16: byte 5 holds depth - 8 - 1, byte 9 bit 1 adds 8 (firmware 6.0 and later).
  const bool extended = e.bitDepth > 8;
  const int depthField = (extended ? e.bitDepth - 8 : e.bitDepth) - 1;
  uint8_t options = 0;
  if (e.clearAfterExposure) options |= 0x01;
  options |= static_cast<uint8_t>((depthField & 0x7) << 1);
  options |= static_cast<uint8_t>((e.leds & 0x7) << 4);
  if (e.waitForTrigger) options |= 0x80;
  out.push_back(options);
  putLe24(out, e.darkMicroseconds);
  uint8_t trigger = 0;
  if (e.disableTrigger2) trigger |= 0x01;
  if (extended) trigger |= 0x02;
  out.push_back(trigger);
  putLe16(out, static_cast<uint32_t>(e.imageIndex & 0x7FF) |
                   (static_cast<uint32_t>(e.bitPosition & 0x1F) << 11));
  std::array<uint8_t, 12> packed{};
  std::copy(out.begin(), out.end(), packed.begin());
  return packed;
}

Message definePattern(const PatternEntry& entry, uint8_t sequence, bool replyRequested) {
  const auto packed = packPatternEntry(entry);
  return write(kPatternLutDefinition, std::vector<uint8_t>(packed.begin(), packed.end()),
               sequence, replyRequested);
}

Message configurePatternLut(uint16_t entries, uint32_t patternsToDisplay, uint8_t sequence,
                            bool replyRequested) {
  checkRange("number of LUT entries", entries, 1, 960);
  std::vector<uint8_t> data;
  data.reserve(6);
  putLe16(data, entries);
  putLe32(data, patternsToDisplay);
  return write(kPatternLutConfiguration, std::move(data), sequence, replyRequested);
}

Message initPatternBmpLoad(uint8_t imageIndex, uint32_t imageBytes, uint8_t sequence,
                           bool secondary, bool replyRequested) {
  checkRange("image index", imageIndex, 0, 31);
  checkRange("image size (bytes)", imageBytes, kImageHeaderBytes, 0xFFFFFFFFu);
  std::vector<uint8_t> data;
  data.reserve(6);
  putLe16(data, imageIndex);
  putLe32(data, imageBytes);
  return write(secondary ? kInitPatternBmpLoadSecondary : kInitPatternBmpLoad, std::move(data),
               sequence, replyRequested);
}

Message patternBmpLoad(std::span<const uint8_t> chunk, uint8_t sequence, bool secondary,
                       bool replyRequested) {
  checkRange("BMP chunk size (bytes)", chunk.size(), 1, kBmpChunkBytes);
  std::vector<uint8_t> data;
  data.reserve(2 + chunk.size());
  putLe16(data, static_cast<uint32_t>(chunk.size()));
  data.insert(data.end(), chunk.begin(), chunk.end());
  return write(secondary ? kPatternBmpLoadSecondary : kPatternBmpLoad, std::move(data), sequence,
               replyRequested);
}

std::vector<Message> uploadPatternImage(uint8_t imageIndex, std::span<const uint8_t> image,
                                        uint8_t firstSequence, bool secondary,
                                        bool replyRequested) {
  std::vector<Message> messages;
  uint8_t sequence = firstSequence;
  messages.push_back(initPatternBmpLoad(imageIndex, static_cast<uint32_t>(image.size()),
                                        sequence++, secondary, replyRequested));
  for (size_t offset = 0; offset < image.size(); offset += kBmpChunkBytes) {
    const size_t n = std::min(kBmpChunkBytes, image.size() - offset);
    messages.push_back(patternBmpLoad(image.subspan(offset, n), sequence++, secondary));
  }
  return messages;
}

size_t replyReportCount(const Report& first) {
  const size_t length = static_cast<size_t>(first[2]) | (static_cast<size_t>(first[3]) << 8);
  return (kHeaderBytes + length + kReportBytes - 1) / kReportBytes;
}

Reply decodeReply(std::span<const uint8_t> reports) {
  if (reports.size() < kHeaderBytes)
    throw Error(ErrorKind::Device, concat("DLPC900 reply: ", std::to_string(reports.size()),
                                       " bytes, shorter than its 4-byte header"));
  Reply reply;
  reply.flags = reports[0];
  reply.sequence = reports[1];
  reply.error = (reports[0] & 0x20) != 0;
  const size_t length = static_cast<size_t>(reports[2]) | (static_cast<size_t>(reports[3]) << 8);
  if (reports.size() < kHeaderBytes + length)
    throw Error(ErrorKind::Device,
                concat("DLPC900 reply: header announces ", std::to_string(length),
                    " data bytes, only ", std::to_string(reports.size() - kHeaderBytes),
                    " arrived (short reply)"));
  reply.data.assign(reports.begin() + kHeaderBytes,
                    reports.begin() + static_cast<std::ptrdiff_t>(kHeaderBytes + length));
  return reply;
}

std::string Version::text() const {
  return concat(std::to_string(major), ".", std::to_string(minor), ".", std::to_string(patch));
}

FirmwareVersion decodeFirmwareVersion(const Reply& reply) {
  if (reply.data.size() < 16)
    throw Error(ErrorKind::Device, concat("DLPC900 reply to Firmware Version: ",
                                       std::to_string(reply.data.size()),
                                       " data bytes, expected 16 (short reply)"));
  auto word = [&](size_t at) {
    Version v;
    v.patch = reply.data[at] | (reply.data[at + 1] << 8);
    v.minor = reply.data[at + 2];
    v.major = reply.data[at + 3];
    return v;
  };
  return {word(0), word(4), word(8), word(12)};
}

uint8_t decodeStatusByte(const Reply& reply, uint16_t command) {
  if (reply.data.empty())
    throw Error(ErrorKind::Device,
                concat("DLPC900 reply to ", commandName(command), ": no data bytes (short reply)"));
  return reply.data[0];
}

HardwareStatus decodeHardwareStatus(const Reply& reply) {
  return HardwareStatus{decodeStatusByte(reply, kHardwareStatus)};
}

std::string HardwareStatus::text() const {
  std::string s = initialized() ? "initialized" : "initialization error";
  if (incompatibleControllerOrDmd()) s += ", incompatible controller or DMD";
  if (dmdResetControllerError()) s += ", DMD reset controller error";
  if (forcedSwapError()) s += ", forced swap error";
  if (secondaryPresent()) s += ", secondary controller present";
  if (sequencerAbort()) s += ", sequencer abort";
  if (sequencerError()) s += ", sequencer error";
  return s;
}

SystemStatus decodeSystemStatus(const Reply& reply) {
  return SystemStatus{decodeStatusByte(reply, kSystemStatus)};
}

std::string SystemStatus::text() const {
  return memoryTestPassed() ? "internal memory test passed" : "internal memory test failed";
}

MainStatus decodeMainStatus(const Reply& reply) {
  return MainStatus{decodeStatusByte(reply, kMainStatus)};
}

std::string MainStatus::text() const {
  std::string s = mirrorsParked() ? "mirrors parked" : "mirrors not parked";
  s += sequencerRunning() ? ", sequencer running" : ", sequencer stopped";
  s += videoFrozen() ? ", video frozen" : ", video running";
  s += sourceLocked() ? ", external source locked" : ", external source not locked";
  s += port1SyncsValid() ? ", port 1 syncs valid" : ", port 1 syncs not valid";
  s += port2SyncsValid() ? ", port 2 syncs valid" : ", port 2 syncs not valid";
  if (raw & 0xC0) {
    char bits[16];
    std::snprintf(bits, sizeof bits, "0x%02x", static_cast<unsigned>(raw & 0xC0));
    s += concat(", reserved bits ", bits, " set");
  }
  return s;
}

std::string toHex(std::span<const uint8_t> bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(bytes.size() * 3);
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (i) s.push_back(' ');
    s.push_back(digits[bytes[i] >> 4]);
    s.push_back(digits[bytes[i] & 0xF]);
  }
  return s;
}

}  // namespace holocast::device::dlpc900
