#include "holocast/device/sink.h"

#include "holocast/device/display.h"
#include "holocast/device/dlpc900_sink.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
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

FilesSink::FilesSink(std::string dir, size_t keep) : dir_(std::move(dir)), keep_(keep) {}

std::string FilesSink::path(uint64_t index) const {
  char name[40];
  std::snprintf(name, sizeof name, "frame-%06llu.png", static_cast<unsigned long long>(index));
  return (std::filesystem::path(dir_) / name).string();
}

void FilesSink::open(int width, int height) {
  checkSize(width, height, "files sink");
  std::error_code error;
  std::filesystem::create_directories(dir_, error);
  if (error || !std::filesystem::is_directory(dir_))
    throwInput("files sink: cannot create directory '" + dir_ + "'" +
               (error ? ": " + error.message() : std::string()));
  const std::string manifest = (std::filesystem::path(dir_) / "manifest.json").string();
  if (::unlink(manifest.c_str()) != 0 && errno != ENOENT)
    throwInput("files sink: cannot remove the older '" + manifest + "': " + std::strerror(errno));
  width_ = width;
  height_ = height;
  channels_ = 0;
  entries_.clear();
  failure_.clear();
  open_ = true;
}

void FilesSink::present(const Frame& frame) {
  checkFrame(frame, width_, height_, open_, "files sink");
  if (channels_ == 0) channels_ = frame.channels;
  if (frame.channels != channels_)
    throw Error(ErrorKind::Internal, "files sink: frame " + std::to_string(frame.index) + " has " +
                                         std::to_string(frame.channels) + " channels, the first had " +
                                         std::to_string(channels_));
  // A frame that cannot be written ends the stream (its temporary is gone already); the frames
  // before it stay and close() lists them.
  try {
    cgh::writePng(path(frame.index), frame.pixels, width_, height_, frame.channels);
  } catch (const Error& e) {
    failure_ = std::string("files sink: ") + e.what();
    throw SinkGone(failure_);
  }
  entries_.push_back({frame.index, frame.time, XXH3_64bits(frame.pixels.data(), frame.pixels.size()),
                      frame.stride, frame.offsetA, frame.offsetB});
  // Rotation: the new frame is whole on disk before the oldest goes.
  if (keep_ > 0 && entries_.size() > keep_) {
    const std::string oldest = path(entries_.front().index);
    if (::unlink(oldest.c_str()) != 0 && errno != ENOENT) {
      failure_ = "files sink: cannot remove '" + oldest + "': " + std::strerror(errno);
      throw SinkGone(failure_);
    }
    entries_.pop_front();
  }
}

void FilesSink::close() {
  if (!open_) return;
  open_ = false;
  nlohmann::json frames = nlohmann::json::array();
  for (const Entry& e : entries_) {
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(e.hash));
    frames.push_back({{"index", e.index},
                      {"time_s", e.time},
                      {"file", std::filesystem::path(path(e.index)).filename().string()},
                      {"xxh3", hash},
                      {"stride", e.stride},
                      {"offset", {e.offsetA, e.offsetB}}});
  }
  nlohmann::json manifest = {
      {"width", width_}, {"height", height_}, {"channels", channels_ == 0 ? 1 : channels_}, {"frames", frames}};
  try {
    cgh::writeFileAtomically((std::filesystem::path(dir_) / "manifest.json").string(),
                             manifest.dump(2) + "\n");
  } catch (const Error& e) {
    // One line that says both, when the disk that refused a frame refuses the manifest too.
    throwInput("files sink: " + std::string(e.what()) +
               (failure_.empty() ? std::string() : " (after " + failure_ + ")"));
  }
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
    size_t keep = 0;
    if (const size_t at = dir.rfind(":keep="); at != std::string::npos) {
      const std::string count = dir.substr(at + 6);
      const bool digits = !count.empty() && count.size() <= 9 &&
                          count.find_first_not_of("0123456789") == std::string::npos;
      if (!digits || std::stoul(count) < 1)
        throwUsage("--sink '" + spec + "': keep=K needs a count of frames from 1 to 999999999");
      keep = std::stoul(count);
      dir.resize(at);
    }
    if (dir.empty()) throwUsage("--sink files:DIR needs a directory");
    return std::make_unique<FilesSink>(dir, keep);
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
  throwUsage("--sink '" + spec + "': unknown sink (expected display[:MONITOR], usb:dlpc900[:SERIAL], "
             "files:DIR[:keep=K] or null)");
}

}  // namespace holocast::device
