// `holocast usb list` and `holocast usb send dlpc900 ...` (runtime/cli/usb_command.h).
#include "holocast/runtime/cli/usb_command.h"

#include <stb_image.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "holocast/device/dlpc900.h"
#include "holocast/device/erle.h"
#include "holocast/device/usb.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"
#include "holocast/cgh/units.h"

namespace holocast::cli {

namespace {

using json = nlohmann::json;
namespace dlpc = device::dlpc900;

std::string hex4(unsigned value) {
  char text[8];
  std::snprintf(text, sizeof text, "%04x", value & 0xFFFF);
  return text;
}

// What a command encodes to, and how its reply reads.
struct Plan {
  std::vector<dlpc::Message> messages;
  enum class Reply { Ack, Firmware, Hardware, System, Main, StatusByte } reply = Reply::Ack;
};

[[noreturn]] void usage(const std::string& command, const std::string& what) {
  throw Error(ErrorKind::Usage, concat("usb send dlpc900 ", command, ": ", what));
}

uint64_t parseUnsigned(const std::string& command, const std::string& key,
                       const std::string& text, uint64_t max) {
  uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value > max)
    usage(command, concat(key, "='", text, "' must be a whole number 0..", std::to_string(max)));
  return value;
}

unsigned parseHex(const std::string& command, const std::string& text, unsigned max) {
  std::string digits = text;
  if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X'))
    digits = digits.substr(2);
  unsigned value = 0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value, 16);
  if (digits.empty() || ec != std::errc() || ptr != end || value > max)
    usage(command, concat("'", text, "' is not a hex number 0..", hex4(max)));
  return value;
}

uint32_t parseMicroseconds(const std::string& command, const std::string& key,
                           const std::string& text) {
  const double seconds = cgh::parseDuration(text, key);
  const double us = std::round(seconds * 1e6);
  if (!(us >= 0 && us <= 0xFFFFFF))
    usage(command, concat(key, "='", text, "' must be 0 .. 16777215us (24 bits of microseconds)"));
  return static_cast<uint32_t>(us);
}

std::map<std::string, std::string> keyValues(const std::string& command,
                                             const std::vector<std::string>& args, size_t first,
                                             std::initializer_list<const char*> keys) {
  std::map<std::string, std::string> values;
  std::string known;
  for (const char* k : keys) known += concat(known.empty() ? "" : ", ", k);
  for (size_t i = first; i < args.size(); ++i) {
    const size_t eq = args[i].find('=');
    if (eq == std::string::npos || eq == 0)
      usage(command, concat("'", args[i], "' is not KEY=VALUE (keys: ", known, ")"));
    const std::string key = args[i].substr(0, eq);
    bool ok = false;
    for (const char* k : keys) ok = ok || key == k;
    if (!ok) usage(command, concat("unknown key '", key, "' (keys: ", known, ")"));
    values[key] = args[i].substr(eq + 1);
  }
  return values;
}

void expectArgs(const std::string& command, const std::vector<std::string>& args, size_t n,
                const char* form) {
  if (args.size() != n) usage(command, concat("takes ", form));
}

bool parseSwitch(const std::string& command, const std::string& key, const std::string& text,
                 const char* yes, const char* no) {
  if (text == yes) return true;
  if (text == no) return false;
  usage(command, concat(key, "='", text, "' must be ", yes, " or ", no));
}

uint8_t parseLeds(const std::string& command, const std::string& text) {
  static const std::map<std::string, uint8_t> names = {
      {"none", 0}, {"red", 1},     {"green", 2},   {"yellow", 3},
      {"blue", 4}, {"magenta", 5}, {"cyan", 6},    {"white", 7}};
  if (auto it = names.find(text); it != names.end()) return it->second;
  if (text.size() == 1 && text[0] >= '0' && text[0] <= '7') return static_cast<uint8_t>(text[0] - '0');
  usage(command, concat("leds='", text,
                     "' must be none, red, green, yellow, blue, magenta, cyan, white or 0..7"));
}

Plan planCommand(const std::string& command, const std::vector<std::string>& args) {
  Plan plan;
  auto one = [&](dlpc::Message m) { plan.messages.push_back(std::move(m)); };
  auto noArgs = [&] { expectArgs(command, args, 0, "no arguments"); };
  if (command == "version") {
    noArgs();
    one(dlpc::readFirmwareVersion(0));
    plan.reply = Plan::Reply::Firmware;
  } else if (command == "hardware-status") {
    noArgs();
    one(dlpc::readHardwareStatus(0));
    plan.reply = Plan::Reply::Hardware;
  } else if (command == "system-status") {
    noArgs();
    one(dlpc::readSystemStatus(0));
    plan.reply = Plan::Reply::System;
  } else if (command == "main-status") {
    noArgs();
    one(dlpc::readMainStatus(0));
    plan.reply = Plan::Reply::Main;
  } else if (command == "error-code" || command == "display-mode") {
    noArgs();
    const uint16_t code = command == "error-code" ? dlpc::kReadErrorCode : dlpc::kDisplayMode;
    one(dlpc::readCommand(code, 0));
    plan.reply = Plan::Reply::StatusByte;
  } else if (command == "power") {
    expectArgs(command, args, 1, "one of normal, standby, reset");
    const std::string& a = args[0];
    if (a == "normal") one(dlpc::setPowerMode(dlpc::PowerMode::Normal, 0));
    else if (a == "standby") one(dlpc::setPowerMode(dlpc::PowerMode::Standby, 0));
    else if (a == "reset") one(dlpc::setPowerMode(dlpc::PowerMode::Reset, 0));
    else usage(command, concat("'", a, "' is not normal, standby or reset"));
  } else if (command == "mode") {
    expectArgs(command, args, 1, "one of video, pattern, video-pattern, on-the-fly");
    const std::string& a = args[0];
    if (a == "video") one(dlpc::setDisplayMode(dlpc::DisplayMode::Video, 0));
    else if (a == "pattern") one(dlpc::setDisplayMode(dlpc::DisplayMode::Pattern, 0));
    else if (a == "video-pattern") one(dlpc::setDisplayMode(dlpc::DisplayMode::VideoPattern, 0));
    else if (a == "on-the-fly" || a == "otf")
      one(dlpc::setDisplayMode(dlpc::DisplayMode::OnTheFly, 0));
    else usage(command, concat("'", a, "' is not video, pattern, video-pattern or on-the-fly"));
  } else if (command == "start" || command == "stop" || command == "pause") {
    noArgs();
    one(dlpc::patternStartStop(command == "start"  ? dlpc::PatternAction::Start
                               : command == "stop" ? dlpc::PatternAction::Stop
                                                   : dlpc::PatternAction::Pause,
                               0));
  } else if (command == "lut") {
    auto kv = keyValues(command, args, 0, {"entries", "patterns"});
    if (!kv.count("entries")) usage(command, "needs entries=N");
    const auto entries = parseUnsigned(command, "entries", kv["entries"], 960);
    const auto patterns =
        kv.count("patterns") ? parseUnsigned(command, "patterns", kv["patterns"], 0xFFFFFFFFu) : 0;
    one(dlpc::configurePatternLut(static_cast<uint16_t>(entries),
                                  static_cast<uint32_t>(patterns), 0));
  } else if (command == "pattern") {
    auto kv = keyValues(command, args, 0,
                        {"index", "exposure", "dark", "bits", "leds", "trigger", "clear",
                         "trigger2", "image", "bit"});
    if (!kv.count("index") || !kv.count("exposure"))
      usage(command, "needs index=N and exposure=T (e.g. exposure=200us)");
    dlpc::PatternEntry e;
    e.patternIndex = static_cast<uint16_t>(parseUnsigned(command, "index", kv["index"], 0xFFFF));
    e.exposureMicroseconds = parseMicroseconds(command, "exposure", kv["exposure"]);
    if (kv.count("dark")) e.darkMicroseconds = parseMicroseconds(command, "dark", kv["dark"]);
    if (kv.count("bits"))
      e.bitDepth = static_cast<int>(parseUnsigned(command, "bits", kv["bits"], 16));
    if (kv.count("leds")) e.leds = parseLeds(command, kv["leds"]);
    if (kv.count("trigger"))
      e.waitForTrigger = parseSwitch(command, "trigger", kv["trigger"], "wait", "none");
    if (kv.count("clear"))
      e.clearAfterExposure = parseSwitch(command, "clear", kv["clear"], "yes", "no");
    if (kv.count("trigger2"))
      e.disableTrigger2 = !parseSwitch(command, "trigger2", kv["trigger2"], "on", "off");
    if (kv.count("image"))
      e.imageIndex = static_cast<uint16_t>(parseUnsigned(command, "image", kv["image"], 0x7FF));
    if (kv.count("bit"))
      e.bitPosition = static_cast<uint8_t>(parseUnsigned(command, "bit", kv["bit"], 23));
    one(dlpc::definePattern(e, 0));
  } else if (command == "upload") {
    if (args.empty()) usage(command, "takes IMAGE.png [index=N]");
    auto kv = keyValues(command, args, 1, {"index"});
    const auto index = kv.count("index") ? parseUnsigned(command, "index", kv["index"], 31) : 0;
    int w = 0, h = 0, channels = 0;
    std::unique_ptr<unsigned char, void (*)(void*)> pixels(
        stbi_load(args[0].c_str(), &w, &h, &channels, 3), stbi_image_free);
    if (!pixels)
      throw Error(ErrorKind::Input,
                  concat(args[0], ": cannot read the image (", stbi_failure_reason(), ")"));
    const std::vector<uint8_t> image = device::encodePatternImage(
        std::span<const uint8_t>(pixels.get(), static_cast<size_t>(w) * h * 3), w, h);
    plan.messages = dlpc::uploadPatternImage(static_cast<uint8_t>(index), image, 0);
  } else if (command == "read") {
    expectArgs(command, args, 1, "CMD (hex, e.g. 0x0205)");
    one(dlpc::readCommand(static_cast<uint16_t>(parseHex(command, args[0], 0xFFFF)), 0));
    plan.reply = Plan::Reply::StatusByte;
  } else if (command == "write") {
    if (args.empty()) usage(command, "takes CMD [BYTE...] in hex, e.g. write 1a1b 03");
    dlpc::Message m;
    m.command = static_cast<uint16_t>(parseHex(command, args[0], 0xFFFF));
    m.replyRequested = true;
    for (size_t i = 1; i < args.size(); ++i)
      m.data.push_back(static_cast<uint8_t>(parseHex(command, args[i], 0xFF)));
    one(std::move(m));
  } else {
    throw Error(ErrorKind::Usage,
                concat("usb send dlpc900: unknown command '", command,
                    "' (version, hardware-status, system-status, main-status, error-code, "
                    "display-mode, power, mode, start, stop, pause, lut, pattern, upload, read, "
                    "write)"));
  }
  for (size_t i = 0; i < plan.messages.size(); ++i)
    plan.messages[i].sequence = static_cast<uint8_t>(i);
  return plan;
}

int runList(const UsbOptions& options) {
  device::UsbContext context;
  json rows = json::array();
  std::vector<device::UsbDeviceInfo> shown;
  for (const auto& info : context.devices()) {
    const auto* known = device::findKnownUsbDevice(info.vendorId, info.productId);
    if (!known && !options.all) continue;
    shown.push_back(info);
    rows.push_back({{"bus", info.bus},
                    {"address", info.address},
                    {"vendor_id", hex4(info.vendorId)},
                    {"product_id", hex4(info.productId)},
                    {"serial", info.serial},
                    {"product", info.product},
                    {"manufacturer", info.manufacturer},
                    {"devnode", info.devnode()},
                    {"profile", known ? known->profile : ""}});
  }
  if (options.json) {
    std::cout << json{{"devices", rows}}.dump(2) << "\n";
    return 0;
  }
  if (shown.empty()) {
    std::string knownList;
    for (const auto& k : device::knownUsbDevices())
      knownList += concat(knownList.empty() ? "" : ", ", hex4(k.vendorId), ":", hex4(k.productId),
                       " ", k.profile, " (", k.description, ")");
    std::cout << "no USB device with a known profile is connected (known: " << knownList
              << "); --all lists every USB device\n";
    return 0;
  }
  std::printf("%-4s %-4s %-9s %-16s %-28s %s\n", "bus", "addr", "id", "serial", "product",
              "profile");
  for (const auto& info : shown) {
    const auto* known = device::findKnownUsbDevice(info.vendorId, info.productId);
    const std::string id = concat(hex4(info.vendorId), ":", hex4(info.productId));
    std::printf("%03d  %03d  %-9s %-16s %-28s %s\n", info.bus, info.address, id.c_str(),
                info.serial.empty() ? "-" : info.serial.c_str(),
                info.product.empty() ? "-" : info.product.c_str(), known ? known->profile : "-");
  }
  return 0;
}

json replyJson(const Plan& plan, const std::optional<dlpc::Reply>& reply, std::string& text) {
  json out;
  if (!reply) {
    text = "sent (no reply requested)";
    return out;
  }
  out["reply_data"] = dlpc::toHex(reply->data);
  // A decoded status byte: "status" and "text" in the JSON, "0xNN: text" for people.
  auto status = [&](uint8_t raw, const std::string& words) {
    out["status"] = raw;
    out["text"] = words;
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", raw);
    text = concat(hex, ": ", words);
  };
  switch (plan.reply) {
    case Plan::Reply::Ack:
      text = "ok (acknowledged)";
      break;
    case Plan::Reply::Firmware: {
      const auto v = dlpc::decodeFirmwareVersion(*reply);
      out["application"] = v.application.text();
      out["api"] = v.api.text();
      out["software_config"] = v.softwareConfig.text();
      out["sequencer_config"] = v.sequencerConfig.text();
      text = concat("application ", v.application.text(), ", API ", v.api.text(),
                 ", software configuration ", v.softwareConfig.text(),
                 ", sequencer configuration ", v.sequencerConfig.text());
      break;
    }
    case Plan::Reply::Hardware: {
      const auto s = dlpc::decodeHardwareStatus(*reply);
      status(s.raw, s.text());
      break;
    }
    case Plan::Reply::System: {
      const auto s = dlpc::decodeSystemStatus(*reply);
      status(s.raw, s.text());
      out["memory_test_passed"] = s.memoryTestPassed();
      break;
    }
    case Plan::Reply::Main: {
      const auto s = dlpc::decodeMainStatus(*reply);
      status(s.raw, s.text());
      out["mirrors_parked"] = s.mirrorsParked();
      out["sequencer_running"] = s.sequencerRunning();
      out["video_frozen"] = s.videoFrozen();
      out["source_locked"] = s.sourceLocked();
      out["port1_syncs_valid"] = s.port1SyncsValid();
      out["port2_syncs_valid"] = s.port2SyncsValid();
      break;
    }
    case Plan::Reply::StatusByte: {
      const uint8_t b = dlpc::decodeStatusByte(*reply, plan.messages.front().command);
      out["status"] = b;
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", b);
      text = concat(hex, " (reply data: ", dlpc::toHex(reply->data), ")");
      break;
    }
  }
  return out;
}

int runSend(const UsbOptions& options) {
  if (options.profile != "dlpc900")
    throw Error(ErrorKind::Usage,
                concat("usb send: unknown profile '", options.profile, "' (known: dlpc900)"));
  const Plan plan = planCommand(options.command, options.args);
  if (options.dryRun) {
    if (options.json) {
      json messages = json::array();
      for (const auto& m : plan.messages) {
        json reports = json::array();
        for (const auto& r : dlpc::toReports(m)) reports.push_back(dlpc::toHex(r));
        messages.push_back({{"command", concat("0x", hex4(m.command))},
                            {"name", dlpc::commandName(m.command)},
                            {"sequence", m.sequence},
                            {"reports", reports}});
      }
      std::cout << json{{"profile", "dlpc900"}, {"dry_run", true}, {"messages", messages}}.dump(2)
                << "\n";
    } else {
      for (const auto& m : plan.messages)
        for (const auto& r : dlpc::toReports(m)) std::cout << dlpc::toHex(r) << "\n";
    }
    return 0;
  }
  const double timeoutSeconds = cgh::parseDuration(options.timeout, "--timeout");
  if (!(timeoutSeconds > 0 && timeoutSeconds <= 3600))
    throw Error(ErrorKind::Usage, concat("--timeout: '", options.timeout, "' must be in (0, 1h]"));
  const int timeoutMs = std::max(1, static_cast<int>(std::lround(timeoutSeconds * 1000)));
  device::UsbContext context;
  device::UsbHidDevice hid(context, dlpc::kVendorId, dlpc::kProductId, options.serial, "DLPC900");
  device::Dlpc900Link link(hid, timeoutMs);
  std::optional<dlpc::Reply> reply;
  for (const auto& m : plan.messages) reply = link.transact(m);
  std::string text;
  json out = replyJson(plan, reply, text);
  if (options.json) {
    out["device"] = hid.info().devnode();
    out["serial"] = hid.info().serial;
    out["messages"] = plan.messages.size();
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << text << "\n";
  }
  return 0;
}

}  // namespace

CLI::App* addUsbCommand(CLI::App& app, UsbOptions& options) {
  CLI::App* usb = app.add_subcommand("usb", "USB control of SLM controllers (TI DLPC900)");
  usb->require_subcommand(1);
  CLI::App* list = usb->add_subcommand("list", "connected USB devices with a known profile");
  list->add_flag("--all", options.all, "every USB device, known or not");
  list->add_flag("--json", options.json, "machine-readable output");
  list->callback([&options] { options.action = "list"; });
  CLI::App* send = usb->add_subcommand(
      "send", "encode a controller command and send it (or print its HID reports: --dry-run)");
  send->add_option("profile", options.profile, "the controller: dlpc900")->required();
  send->add_option("command", options.command,
                   "version, hardware-status, system-status, main-status, error-code, "
                   "display-mode, power, mode, start, stop, pause, lut, pattern, upload, read, "
                   "write")
      ->required();
  send->add_option("args", options.args, "the command's arguments");
  send->add_option("--serial", options.serial, "the controller's USB serial number");
  send->add_flag("--dry-run", options.dryRun,
                 "print each 64-byte HID report, one a line in hex; open no device");
  send->add_option("--timeout", options.timeout, "per HID report, with a unit (e.g. 500ms)")
      ->capture_default_str();
  send->add_flag("--json", options.json, "machine-readable output");
  send->callback([&options] { options.action = "send"; });
  return usb;
}

int runUsbCommand(const UsbOptions& options) {
  if (options.action == "list") return runList(options);
  return runSend(options);
}

}  // namespace holocast::cli
