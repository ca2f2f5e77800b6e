// TI DLPC900 USB command encoders and reply decoders (DLP LightCrafter 6500/9000, TI PLM), per
// TI's "DLPC900 Programmer's Guide" (DLPU018, revision J, June 2024; table numbers below are
// that revision's). Pure functions: no I/O, no global state; the USB transport is device/usb.h.
//
// Checked against TI's own host code, the DLPC900REF-GUI sources (API.c, API.h and usb.h as
// published in RhojAnn/DLPC900_CLI lib/, and the GUI's mainwindow.cpp, splash.c, compress.c and
// pattern.c; each layout below names the function it was checked against). Our own code: only
// the byte layouts were compared, nothing was copied.
//
// The wire format (guide §1.2, "USB HID protocol" and Tables 1-5 / 1-7): a message is
//   byte 0  flags: bit 7 read (1) / write (0), bit 6 reply requested, bit 5 error (replies
//           only), bits 2:0 destination (0 for regular DLPC900 operation)
//   byte 1  sequence number (the reply echoes it)
//   byte 2-3 payload length, LSB first: the 2 command bytes plus the data
//   byte 4-5 the USB command (sub-address), LSB first: 0x1A1B goes out as 1B 1A
//   byte 6.. the data, every multi-byte field LSB first
// (checked against hidMessageStruct in TI's usb.h: flags bit fields dest:3, reserved:2, nack:1,
// reply:1, rw:1 from the least significant bit, then seq, then a 16-bit length that counts the
// command; and LCR_PrepReadCmd / LCR_PrepWriteCmd in API.c, which set length = data bytes + 2)
// cut into 64-byte HID reports (report ID 0 is the transport's business: raw libusb interrupt
// transfers carry the 64 bytes, hidapi would prepend the 0, as TI's LCR_SendMsg does). Only the
// first report carries the header; continuation reports carry 64 bytes of data each; the last
// report is zero-padded. The controller's command buffer holds 512 bytes, so a message is at
// most 4 + 508 bytes (the 1A2B image chunk of 504 bytes fills it exactly: 8 reports).
// A reply is flags (the error bit set when the command failed or does not exist), sequence,
// data length (LSB first; it does not count a command) and the data, in as many reports (TI's
// LCR_Read: a reply with the nack bit or a zero length is a failure; the data starts at byte 4).
//
// Errors: an argument out of the guide's range is Error(Usage) naming the field and its range;
// a malformed reply is Error(Device) ("DLPC900 reply: ..."). Thread-safe (no shared state).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace holocast::device::dlpc900 {

constexpr uint16_t kVendorId = 0x0451;
constexpr uint16_t kProductId = 0xC900;
constexpr size_t kReportBytes = 64;
constexpr size_t kHeaderBytes = 4;
constexpr size_t kMaxPayloadBytes = 508;   // 512-byte command buffer less the 4 header bytes
constexpr size_t kBmpChunkBytes = 504;     // 1A2B: 508 less its command and length fields
constexpr size_t kImageHeaderBytes = 48;   // the pattern image header of guide §2.4.2

using Report = std::array<uint8_t, kReportBytes>;

// USB commands (sub-addresses) used here, from the guide's command tables; codes and data sizes
// checked against CmdList in TI's API.c (STATUS_HW/SYS/MAIN 1 byte read, GET_VERSION 16 bytes,
// POWER_CONTROL, DISP_MODE, PAT_START_STOP 1 byte, PAT_CONFIG 6, MBOX_DATA 12,
// PATMEM_LOAD_INIT_PRIMARY/SECONDARY 6, PATMEM_LOAD_DATA_* variable, READ_ERROR_CODE 1).
constexpr uint16_t kReadErrorCode = 0x0100;
constexpr uint16_t kPowerMode = 0x0200;
constexpr uint16_t kFirmwareVersion = 0x0205;
constexpr uint16_t kHardwareStatus = 0x1A0A;
constexpr uint16_t kSystemStatus = 0x1A0B;
constexpr uint16_t kMainStatus = 0x1A0C;
constexpr uint16_t kDisplayMode = 0x1A1B;
constexpr uint16_t kPatternStartStop = 0x1A24;
constexpr uint16_t kInitPatternBmpLoad = 0x1A2A;    // primary controller (0x1A2C: secondary)
constexpr uint16_t kPatternBmpLoad = 0x1A2B;        // primary controller (0x1A2D: secondary)
constexpr uint16_t kPatternLutConfiguration = 0x1A31;
constexpr uint16_t kPatternLutDefinition = 0x1A34;
constexpr uint16_t kInitPatternBmpLoadSecondary = 0x1A2C;
constexpr uint16_t kPatternBmpLoadSecondary = 0x1A2D;

// A message before it is cut into reports. `data` excludes the two command bytes.
struct Message {
  bool read = false;
  bool replyRequested = false;
  uint8_t sequence = 0;
  uint16_t command = 0;
  std::vector<uint8_t> data;
};

// The command's name as the guide titles it ("Display Mode Selection"), or "command 0xXXXX".
std::string commandName(uint16_t command);

// Cuts a message into 64-byte reports (header in the first, data continuing in the next ones,
// the last zero-padded). Error(Usage) when the payload exceeds kMaxPayloadBytes.
std::vector<Report> toReports(const Message& message);

// --- encoders: one per command; `sequence` is the header's sequence byte --------------------
// Writes request a reply by default (bit 6): the guide allows it, and the reply's error bit is
// the only way to learn that the controller refused a command. (TI's LCR_PrepWriteCmd leaves the
// bit clear unless a caller sets it, as LCR_SetPatternConfig does.) The exception is the image
// data of 1A2B/1A2D, sent without a reply request as TI's LCR_SendMsg always does.

// Reads with no data (flags 0xC0, as the guide's Table 1-5 read example and TI's
// LCR_PrepReadCmd: rw 1, reply 1, sequence 0, length 2): firmware version
// (0x0205), hardware status (0x1A0A), system status (0x1A0B), main status (0x1A0C), error code
// (0x0100).
Message readCommand(uint16_t command, uint8_t sequence);
Message readFirmwareVersion(uint8_t sequence);
Message readHardwareStatus(uint8_t sequence);
Message readSystemStatus(uint8_t sequence);
Message readMainStatus(uint8_t sequence);

// Power Mode (0x0200), byte 0: 0 normal, 1 standby, 2 software reset (checked against TI's
// LCR_SetPowerMode, which refuses values above 2, and the GUI's power-on / standby / reset
// buttons, which send 0, 1 and 2).
enum class PowerMode : uint8_t { Normal = 0, Standby = 1, Reset = 2 };
Message setPowerMode(PowerMode mode, uint8_t sequence, bool replyRequested = true);

// Display Mode Selection (0x1A1B), byte 0 bits 1:0: 0 video, 1 pre-stored pattern, 2 video
// pattern, 3 pattern on-the-fly (checked against TI's LCR_SetMode and API_DisplayMode_t).
enum class DisplayMode : uint8_t { Video = 0, Pattern = 1, VideoPattern = 2, OnTheFly = 3 };
Message setDisplayMode(DisplayMode mode, uint8_t sequence, bool replyRequested = true);

// Pattern Display Start/Stop (0x1A24), byte 0 bits 1:0: 0 stop, 1 pause, 2 start (checked
// against TI's LCR_PatternDisplay).
enum class PatternAction : uint8_t { Stop = 0, Pause = 1, Start = 2 };
Message patternStartStop(PatternAction action, uint8_t sequence, bool replyRequested = true);

// Pattern Display LUT Definition (0x1A34), 12 data bytes:
//   1:0  pattern index (16 bits)            4:2  exposure, µs (24 bits)
//   5    bit 0 clear after exposure, bits 3:1 bit depth - 1 (bit depths 9-16: with byte 9
//        bit 1), bits 6:4 LEDs (1 red, 2 green, 4 blue, sums), bit 7 wait for trigger
//   8:6  dark time after the exposure, µs (24 bits)
//   9    bit 0 1 = disable trigger 2 output for this pattern, bit 1 extended bit depth (FW 6+)
//   11:10 bits 10:0 image pattern index, bits 15:11 bit position in that 24-bit image
// Checked against TI's LCR_AddToPatLut (API.c), which builds the same 12 bytes: byte 5 =
// clear | ((depth - 1) & 7) << 1 | leds << 4 | trigger << 7, byte 9 bit 1 = depth > 8, bytes
// 11:10 = image & 0x7FF | (bit & 0x1F) << 11. Byte 9 bit 0 is the one thing TI's code does not
// settle: LCR_AddToPatLut writes bit 0 = NOT its argument, which API.c documents as
// "DisTrigOut2, 1 = disable" (so bit 0 = 1 would mean enabled) while API.h names it TrigOut2
// and the GUI passes its trigger-out-2 checkbox (on by default) to it (so bit 0 = 0 for an
// enabled output, as here and as in the guide's example below).
// The guide's §5 on-the-fly example: pattern 0 (200 µs red 1-bit) = 00 00 C8 00 00 11 00 00 00
// 00 00 00; pattern 1 (400 µs green 2-bit, bit 1 of image 0) = 01 00 90 01 00 23 00 00 00 00 00 08.
struct PatternEntry {
  uint16_t patternIndex = 0;
  uint32_t exposureMicroseconds = 0;  // < 2^24
  bool clearAfterExposure = true;
  int bitDepth = 1;                   // 1..16 (9..16 set the extended bit)
  uint8_t leds = 0b111;               // bit 0 red, bit 1 green, bit 2 blue
  bool waitForTrigger = false;
  uint32_t darkMicroseconds = 0;      // < 2^24
  bool disableTrigger2 = false;
  uint16_t imageIndex = 0;            // < 2048
  uint8_t bitPosition = 0;            // < 24
};
std::array<uint8_t, 12> packPatternEntry(const PatternEntry& entry);
Message definePattern(const PatternEntry& entry, uint8_t sequence, bool replyRequested = true);

// Pattern Display LUT Configuration (0x1A31, Tables 2-138/2-139), 6 data bytes: 1:0 number of
// LUT entries (bits 10:0, 1..400; 960 for the DLP5500), 5:2 number of patterns to display
// (0: repeat forever). Checked against TI's LCR_SetPatternConfig (16-bit count, then 32 bits)
// and the GUI's updateLUT, which passes the entry count and 0 to repeat, else the count.
Message configurePatternLut(uint16_t entries, uint32_t patternsToDisplay, uint8_t sequence,
                            bool replyRequested = true);

// Initialize Pattern BMP Load (0x1A2A; 0x1A2C for the secondary controller), 6 data bytes:
// 1:0 image index (bits 4:0, 0..17 per the guide's text; 5 bits are checked here), 5:2 number
// of bytes of the compressed image including its 48-byte header. Checked against TI's
// LCR_InitPatternMemLoad (16-bit index, 32-bit size), to which the GUI passes what
// SPL_ConvImageToSplash returns: header + compressed body.
Message initPatternBmpLoad(uint8_t imageIndex, uint32_t imageBytes, uint8_t sequence,
                           bool secondary = false, bool replyRequested = true);

// Pattern BMP Load (0x1A2B; 0x1A2D): 1:0 bytes in this packet (bits 9:0), then those bytes;
// at most kBmpChunkBytes (504) per message, the first one starting with the 48-byte header.
// Checked against TI's LCR_pattenMemLoad: 512 - 4 (header) - 2 (command) - 2 = 504 bytes a
// message ("the last -2 is to workaround a bug in bootloader"), a 16-bit count, then the data.
// No reply is requested by default: TI's LCR_SendMsg clears the reply bit of every 1A2B/1A2D.
Message patternBmpLoad(std::span<const uint8_t> chunk, uint8_t sequence, bool secondary = false,
                       bool replyRequested = false);

// The guide's upload sequence for one image (§5, "Pattern On-The-Fly" example): 1A2A with
// the image's size, then 1A2B with consecutive 504-byte chunks of `image` (header + ERLE body,
// device/erle.h) and a shorter last one. Sequence numbers count up from `firstSequence`.
// `replyRequested` applies to the 1A2A; the 1A2B chunks request none (as TI's host sends them).
// The caller sends images in reverse index order, as the guide requires (TI's GUI
// updatePatternMemory uploads image totalSplashImages - 1 first).
std::vector<Message> uploadPatternImage(uint8_t imageIndex, std::span<const uint8_t> image,
                                        uint8_t firstSequence, bool secondary = false,
                                        bool replyRequested = true);

// --- replies --------------------------------------------------------------------------------
struct Reply {
  uint8_t flags = 0;
  uint8_t sequence = 0;
  bool error = false;  // flags bit 5: "command not found or command failed"
  std::vector<uint8_t> data;
};

// How many 64-byte reports a reply whose first report is `first` takes (from its length).
size_t replyReportCount(const Report& first);
// Decodes a reply from its reports concatenated (64·n bytes). Error(Device) when there are
// fewer bytes than the header's length asks for.
Reply decodeReply(std::span<const uint8_t> reports);

// Firmware version (0x0205): four 32-bit words, LSB first: application, API, software
// configuration and sequencer configuration revisions; each word is major (byte 3), minor
// (byte 2), patch (bytes 1:0). Checked against TI's LCR_GetVersion ("BITS 0:15 PATCH NUMBER,
// BITS 16:23 MINOR REVISION, BITS 24:31 MAJOR REVISION", data bytes 0-3, 4-7, 8-11, 12-15 in
// that order) and the GUI's getVersion, which prints major.minor.patch that way.
struct Version {
  int major = 0, minor = 0, patch = 0;
  std::string text() const;  // "6.0.0"
};
struct FirmwareVersion {
  Version application, api, softwareConfig, sequencerConfig;
};
FirmwareVersion decodeFirmwareVersion(const Reply& reply);

// Hardware Status (0x1A0A), byte 0: bit 0 internal initialization successful, bit 1
// incompatible controller or DMD, bit 2 DMD reset controller error, bit 3 forced swap error,
// bit 4 secondary controller present, bit 6 sequencer abort, bit 7 sequencer error. Checked
// against TI's GUI getStatus (mainwindow.cpp), whose checkboxes read BIT0 internalInit, BIT1
// incompatibleASICorDMD, BIT2 DMDResetWaveformControllerErr, BIT3 forcedSwapErr, BIT4
// slaveReady, BIT6 seqAbortStatus, BIT7 seqErr; API.c's LCR_GetStatus only says "status
// information on the DLPC900's sequencer, DMD controller and initialization".
struct HardwareStatus {
  uint8_t raw = 0;
  bool initialized() const { return raw & 0x01; }
  bool incompatibleControllerOrDmd() const { return raw & 0x02; }
  bool dmdResetControllerError() const { return raw & 0x04; }
  bool forcedSwapError() const { return raw & 0x08; }
  bool secondaryPresent() const { return raw & 0x10; }
  bool sequencerAbort() const { return raw & 0x40; }
  bool sequencerError() const { return raw & 0x80; }
  std::string text() const;
};
HardwareStatus decodeHardwareStatus(const Reply& reply);

// System Status (0x1A0B), byte 0: bit 0 internal memory test passed. API.c's LCR_GetStatus:
// "provides DLPC900 status on internal memory tests"; TI's GUI getStatus ticks its
// internalMemTest checkbox on BIT0. The other bits are not read by TI's code.
struct SystemStatus {
  uint8_t raw = 0;
  bool memoryTestPassed() const { return raw & 0x01; }
  std::string text() const;  // "internal memory test passed" / "... failed"
};
SystemStatus decodeSystemStatus(const Reply& reply);

// Main Status (0x1A0C), byte 0: bit 0 DMD mirrors parked, bit 1 sequencer running, bit 2 video
// frozen, bit 3 external video source locked, bit 4 port 1 syncs valid, bit 5 port 2 syncs
// valid. Bits 0-3 are checked against TI's GUI getStatus (mainwindow.cpp): BIT0 DMDParkStatus,
// BIT1 sequencerRunState, BIT2 videoState (the "video running" box is ticked when BIT2 is
// clear), BIT3 extSourceLocked; API.c's LCR_GetStatus: "DMD park status and DLPC900 sequencer,
// frame buffer, and gamma correction status". TI's code reads neither bit 4 nor bit 5: those
// two follow the guide's table as slmsuite's texasinstruments.py and other open hosts give it.
struct MainStatus {
  uint8_t raw = 0;
  bool mirrorsParked() const { return raw & 0x01; }
  bool sequencerRunning() const { return raw & 0x02; }
  bool videoFrozen() const { return raw & 0x04; }
  bool sourceLocked() const { return raw & 0x08; }
  bool port1SyncsValid() const { return raw & 0x10; }
  bool port2SyncsValid() const { return raw & 0x20; }
  // "mirrors not parked, sequencer running, video running, external source not locked, port 1
  // syncs not valid, port 2 syncs not valid" (every bit named, set or not).
  std::string text() const;
};
MainStatus decodeMainStatus(const Reply& reply);

// The first status byte of a reply (system status 0x1A0B, main status 0x1A0C, display mode,
// error code), Error(Device) on an empty reply.
uint8_t decodeStatusByte(const Reply& reply, uint16_t command);

// "00 40 01 ..." (lowercase, one space between bytes): how --dry-run prints a report.
std::string toHex(std::span<const uint8_t> bytes);

}  // namespace holocast::device::dlpc900
