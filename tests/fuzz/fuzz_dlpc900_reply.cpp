// DLPC900 USB replies (device/dlpc900.h): the input is the reply's reports as they arrive,
// decoded as every reply holocast reads; a malformed one is Error(Device). Two properties of
// the transport are checked too: the reports replyReportCount asks for always decode, and a
// message cut into reports by toReports (built from the same bytes) reads back exactly.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "holocast/device/dlpc900.h"
#include "tests/fuzz/fuzz_support.h"

using namespace holocast;
namespace dlpc = holocast::device::dlpc900;
using fuzz::require;

namespace {

constexpr fuzz::Kinds kDevice = {ErrorKind::Device};

void decodeAll(std::span<const uint8_t> bytes) {
  dlpc::Reply reply;
  if (!fuzz::attempt([&] { reply = dlpc::decodeReply(bytes); }, kDevice)) return;
  require(reply.error == ((reply.flags & 0x20) != 0), "the error bit");
  require(bytes.size() >= dlpc::kHeaderBytes + reply.data.size(), "data beyond the reports");
  fuzz::attempt(
      [&] {
        const dlpc::FirmwareVersion v = dlpc::decodeFirmwareVersion(reply);
        (void)v.application.text();
        (void)v.api.text();
        (void)v.softwareConfig.text();
        (void)v.sequencerConfig.text();
      },
      kDevice);
  fuzz::attempt([&] { (void)dlpc::decodeHardwareStatus(reply).text(); }, kDevice);
  fuzz::attempt([&] { (void)dlpc::decodeSystemStatus(reply).text(); }, kDevice);
  fuzz::attempt([&] { (void)dlpc::decodeMainStatus(reply).text(); }, kDevice);
  fuzz::attempt([&] { (void)dlpc::decodeStatusByte(reply, dlpc::kMainStatus); }, kDevice);
}

void roundTrip(std::span<const uint8_t> bytes) {
  if (bytes.size() < 4) return;
  dlpc::Message m;
  m.read = bytes[0] & 1;
  m.replyRequested = bytes[0] & 2;
  m.sequence = bytes[1];
  m.command = uint16_t(bytes[2] | bytes[3] << 8);
  m.data.assign(bytes.begin() + 4, bytes.end());
  std::vector<dlpc::Report> reports;
  if (!fuzz::attempt([&] { reports = dlpc::toReports(m); }, {ErrorKind::Usage})) {
    require(m.data.size() + 2 > dlpc::kMaxPayloadBytes, "a message that fits was refused");
    return;
  }
  require(m.data.size() + 2 <= dlpc::kMaxPayloadBytes, "a message too long was cut");
  const size_t stream = dlpc::kHeaderBytes + 2 + m.data.size();
  require(reports.size() == (stream + dlpc::kReportBytes - 1) / dlpc::kReportBytes,
          "the number of reports");
  std::vector<uint8_t> all;
  for (const dlpc::Report& r : reports) all.insert(all.end(), r.begin(), r.end());
  require(all[0] == ((m.read ? 0x80 : 0) | (m.replyRequested ? 0x40 : 0)), "the flags byte");
  require(all[1] == m.sequence, "the sequence byte");
  require(size_t(all[2] | all[3] << 8) == 2 + m.data.size(), "the length field");
  require(uint16_t(all[4] | all[5] << 8) == m.command, "the command bytes");
  require(std::equal(m.data.begin(), m.data.end(), all.begin() + 6), "the data");
  for (size_t k = stream; k < all.size(); ++k) require(all[k] == 0, "the padding");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> bytes(data, size);
  decodeAll(bytes);
  if (size >= dlpc::kReportBytes) {
    dlpc::Report first;
    std::copy(data, data + dlpc::kReportBytes, first.begin());
    const size_t needed = dlpc::replyReportCount(first) * dlpc::kReportBytes;
    if (needed <= size)
      require(fuzz::attempt([&] { dlpc::decodeReply(bytes.first(needed)); }, kDevice),
              "the reports replyReportCount asks for do not decode");
  }
  (void)dlpc::toHex(bytes.first(std::min<size_t>(size, 64)));
  roundTrip(bytes);
  return 0;
}
