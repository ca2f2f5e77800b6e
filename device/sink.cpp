#include "holocast/device/sink.h"

#include "holocast/device/display.h"
#include "holocast/device/dlpc900_sink.h"

#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <xxhash.h>

#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_output.h"

namespace holocast::device {
namespace {

void checkFrame(const Frame& frame, int width, int height, bool open, const char* sink) {
  if (!open) throw Error(ErrorKind::Internal, std::string(sink) + ": present() before open()");
  if (frame.width != width || frame.height != height ||
      (frame.channels != 1 && frame.channels != 3) ||
      frame.pixels.size() != size_t(width) * size_t(height) * size_t(frame.channels))
    throw Error(ErrorKind::Internal,
                std::string(sink) + ": frame " + std::to_string(frame.index) + " is " +
                    std::to_string(frame.width) + "x" + std::to_string(frame.height) + " with " +
                    std::to_string(frame.pixels.size()) + " bytes in " + std::to_string(frame.channels) +
                    " channels, expected " +
                    std::to_string(width) + "x" + std::to_string(height));
}

void checkSize(int width, int height, const char* sink) {
  if (width < 1 || height < 1)
    throw Error(ErrorKind::Internal, std::string(sink) + ": size " + std::to_string(width) + "x" +
                                         std::to_string(height) + " is not at least 1x1");
}

}  // namespace

std::string hashHex(std::span<const uint8_t> bytes) {
  XXH64_hash_t hash = XXH3_64bits(bytes.data(), bytes.size());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

FilesSink::FilesSink(std::string dir) : dir_(std::move(dir)) {}

void FilesSink::open(int width, int height) {
  checkSize(width, height, "files sink");
  std::error_code error;
  std::filesystem::create_directories(dir_, error);
  if (error || !std::filesystem::is_directory(dir_))
    throwInput("files sink: cannot create directory '" + dir_ + "'" +
               (error ? ": " + error.message() : std::string()));
  width_ = width;
  height_ = height;
  channels_ = 0;
  entries_.clear();
  open_ = true;
}

void FilesSink::present(const Frame& frame) {
  checkFrame(frame, width_, height_, open_, "files sink");
  char name[40];
  std::snprintf(name, sizeof name, "frame-%06llu.png", static_cast<unsigned long long>(frame.index));
  if (channels_ == 0) channels_ = frame.channels;
  if (frame.channels != channels_)
    throw Error(ErrorKind::Internal, "files sink: frame " + std::to_string(frame.index) + " has " +
                                         std::to_string(frame.channels) + " channels, the first had " +
                                         std::to_string(channels_));
  cgh::writePng((std::filesystem::path(dir_) / name).string(), frame.pixels, width_, height_,
                    frame.channels);
  entries_.push_back({frame.index, frame.time, name, hashHex(frame.pixels), frame.stride,
                      frame.offsetA, frame.offsetB});
}

void FilesSink::close() {
  if (!open_) return;
  nlohmann::json frames = nlohmann::json::array();
  for (const Entry& e : entries_) {
    frames.push_back({{"index", e.index},
                      {"time_s", e.time},
                      {"file", e.file},
                      {"xxh3", e.hash},
                      {"stride", e.stride},
                      {"offset", {e.offsetA, e.offsetB}}});
  }
  nlohmann::json manifest = {
      {"width", width_}, {"height", height_}, {"channels", channels_ == 0 ? 1 : channels_}, {"frames", frames}};
  cgh::writeFileAtomically((std::filesystem::path(dir_) / "manifest.json").string(),
                               manifest.dump(2) + "\n");
  open_ = false;
}

std::string FilesSink::describe() const { return "files:" + dir_; }

void NullSink::open(int width, int height) {
  checkSize(width, height, "null sink");
  width_ = width;
  height_ = height;
}

void NullSink::present(const Frame& frame) {
  checkFrame(frame, width_, height_, width_ > 0, "null sink");
  ++frames_;
  bytes_ += frame.pixels.size();
}

std::string NullSink::describe() const { return "null"; }

std::unique_ptr<FrameSink> makeSink(const std::string& spec, const SinkOptions& options) {
  if (spec == "null") return std::make_unique<NullSink>();
  if (spec.rfind("files:", 0) == 0) {
    std::string dir = spec.substr(6);
    if (dir.empty()) throwUsage("--sink files:DIR needs a directory");
    return std::make_unique<FilesSink>(dir);
  }
  if (spec == "display" || spec.rfind("display:", 0) == 0) {
    DisplayOptions d;
    d.monitor = spec.size() > 8 ? spec.substr(8) : std::string();
    d.allowPrimary = options.allowPrimary;
    d.validation = options.validation;
    return std::make_unique<DisplaySink>(d);
  }
  if (spec == "usb:dlpc900" || spec.rfind("usb:dlpc900:", 0) == 0) {
    Dlpc900SinkOptions d;
    d.serial = spec.size() > 12 ? spec.substr(12) : std::string();
    d.patternBits = options.patternBits;
    d.exposure = options.patternExposureMicroseconds;
    return std::make_unique<Dlpc900Sink>(d);
  }
  if (spec == "usb" || spec.rfind("usb:", 0) == 0)
    throwUsage("--sink '" + spec + "': the USB sinks are usb:dlpc900[:SERIAL]");
  throwUsage("--sink '" + spec + "': unknown sink (expected display[:MONITOR], usb:dlpc900[:SERIAL], files:DIR or null)");
}

}  // namespace holocast::device
