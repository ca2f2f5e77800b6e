// spec §7 (kinoform) and §8 (PREFIX.npy, PREFIX.png, PREFIX.json); spec §10 (no partial output).
// The .npy layout follows numpy's format description (numpy/lib/format.py, version 1.0).
#include "holocast/cgh/hologram_output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_image_write.h>
#include <xxhash.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "holocast/cgh/error.h"

namespace holocast::cgh {
namespace {

static_assert(sizeof(std::complex<float>) == 8, "complex64 is two packed floats");

// The field as '<c8' bytes: on a little-endian machine its own memory, else byte-swapped.
std::vector<uint8_t> littleEndianBytes(std::span<const std::complex<float>> field) {
  std::vector<uint8_t> bytes(field.size_bytes());
  if (!bytes.empty()) std::memcpy(bytes.data(), field.data(), bytes.size());
  if constexpr (std::endian::native == std::endian::big) {
    for (size_t i = 0; i + 4 <= bytes.size(); i += 4) {
      std::swap(bytes[i], bytes[i + 3]);
      std::swap(bytes[i + 1], bytes[i + 2]);
    }
  }
  return bytes;
}

// Sides of zero are allowed only where the format has a meaning for them (.npy, not PNG).
void checkShape(std::span<const std::complex<float>> field, int width, int height, const char* what,
                int minimumSide = 1) {
  if (width < minimumSide || height < minimumSide ||
      field.size() != static_cast<size_t>(width) * static_cast<size_t>(height)) {
    throw Error(ErrorKind::Internal, std::string(what) + ": field has " +
                                         std::to_string(field.size()) + " samples, expected " +
                                         std::to_string(width) + "x" + std::to_string(height));
  }
}

std::string describeWriteFailure(const std::string& path, int error) {
  namespace fs = std::filesystem;
  if (error == ENOENT) {
    fs::path directory = fs::path(path).parent_path();
    std::error_code ignored;
    if (!directory.empty() && !fs::is_directory(directory, ignored)) {
      return "cannot write '" + path + "': directory '" + directory.string() + "' does not exist";
    }
  }
  return "cannot write '" + path + "': " + std::strerror(error);
}

// Writes the whole of `bytes` to a new file at `path`; returns 0 or the errno of the failure.
int writeWholeFile(const std::string& path, std::string_view bytes) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) return errno;
  const char* cursor = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    ssize_t written = ::write(fd, cursor, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      int error = errno;
      ::close(fd);
      return error;
    }
    cursor += written;
    left -= static_cast<size_t>(written);
  }
  // close reports delayed write errors (NFS, quota), so it is checked too.
  if (::close(fd) != 0) return errno;
  return 0;
}

struct PendingFile {
  std::string path;
  std::string_view bytes;
};

// The files being written now, for removeFilesInFlight() in a signal handler: fixed slots of
// plain bytes (no allocation, no lock), each guarded by a sequence number that is odd while its
// paths are being copied in, so that the handler never acts on a half-written path.
constexpr int kInFlightSlots = 32;
constexpr size_t kInFlightPathBytes = 4096;  // PATH_MAX: a longer path cannot be opened anyway

struct InFlightSlot {
  std::atomic<int> state{0};  // kFree, kClaimed, kWriting, kRenaming
  std::atomic<unsigned> sequence{0};
  char temporary[kInFlightPathBytes];
  char target[kInFlightPathBytes];
};
enum : int { kFree, kClaimed, kWriting, kRenaming };
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<unsigned>::is_always_lock_free,
              "the signal handler reads the slots");

InFlightSlot gInFlight[kInFlightSlots];

// One file of a write in progress, in a slot while it lives: its temporary is removed by
// removeFilesInFlight(), and once renaming() is called its target too (a set of files renamed
// in part is no output at all, spec §10).
class InFlight {
 public:
  InFlight(const std::string& temporary, const std::string& target) {
    if (temporary.size() >= kInFlightPathBytes || target.size() >= kInFlightPathBytes)
      throwInput("cannot write '" + target + "': " + std::strerror(ENAMETOOLONG));
    for (InFlightSlot& s : gInFlight) {
      int expected = kFree;
      if (s.state.compare_exchange_strong(expected, kClaimed)) {
        slot_ = &s;
        break;
      }
    }
    if (!slot_)
      throw Error(ErrorKind::Internal, "more than " + std::to_string(kInFlightSlots) +
                                           " files are being written at once");
    slot_->sequence.fetch_add(1);  // odd: being copied
    std::memcpy(slot_->temporary, temporary.c_str(), temporary.size() + 1);
    std::memcpy(slot_->target, target.c_str(), target.size() + 1);
    slot_->sequence.fetch_add(1);
    slot_->state = kWriting;  // before the temporary exists
  }
  ~InFlight() { slot_->state = kFree; }
  InFlight(const InFlight&) = delete;
  InFlight& operator=(const InFlight&) = delete;
  void renaming() { slot_->state = kRenaming; }  // before the first rename of its set

 private:
  InFlightSlot* slot_ = nullptr;
};

// All or nothing, as far as POSIX lets one get: every file goes to its temporary first; only
// when all are complete are they renamed, in the order given. A rename that still fails (a race
// with another process) removes this call's files again, so no file of a failed write remains.
void writeFilesTogether(std::span<const PendingFile> files) {
  for (const PendingFile& file : files) {
    struct stat info {};
    if (::stat(file.path.c_str(), &info) == 0 && S_ISDIR(info.st_mode)) {
      throwInput("cannot write '" + file.path + "': it is a directory");
    }
  }
  const std::string suffix = ".tmp-" + std::to_string(::getpid());
  std::vector<std::string> temporaries;
  std::vector<std::unique_ptr<InFlight>> inFlight;
  auto removeTemporaries = [&](size_t from) {
    for (size_t i = from; i < temporaries.size(); ++i) ::unlink(temporaries[i].c_str());
  };
  for (const PendingFile& file : files) {
    temporaries.push_back(file.path + suffix);
    try {
      inFlight.push_back(std::make_unique<InFlight>(temporaries.back(), file.path));
    } catch (...) {
      temporaries.pop_back();
      removeTemporaries(0);
      throw;
    }
    if (int error = writeWholeFile(temporaries.back(), file.bytes); error != 0) {
      removeTemporaries(0);
      throwInput(describeWriteFailure(file.path, error));
    }
  }
  for (const auto& f : inFlight) f->renaming();
  for (size_t i = 0; i < files.size(); ++i) {
    if (::rename(temporaries[i].c_str(), files[i].path.c_str()) != 0) {
      int error = errno;
      removeTemporaries(i);
      for (size_t done = 0; done < i; ++done) ::unlink(files[done].path.c_str());
      throwInput(describeWriteFailure(files[i].path, error));
    }
  }
}

}  // namespace

void removeFilesInFlight() noexcept {
  for (InFlightSlot& s : gInFlight) {
    const int state = s.state.load();
    if (state != kWriting && state != kRenaming) continue;
    const unsigned before = s.sequence.load();
    if (before % 2) continue;
    char temporary[kInFlightPathBytes], target[kInFlightPathBytes];
    std::memcpy(temporary, s.temporary, sizeof temporary);
    std::memcpy(target, s.target, sizeof target);
    if (s.sequence.load() != before) continue;  // reused meanwhile: another file's paths
    temporary[kInFlightPathBytes - 1] = target[kInFlightPathBytes - 1] = '\0';
    ::unlink(temporary);
    if (state == kRenaming) ::unlink(target);
  }
}

namespace {

void appendToVector(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<uint8_t>*>(context);
  auto* begin = static_cast<const uint8_t*>(data);
  out->insert(out->end(), begin, begin + size);
}

std::string_view asChars(const std::vector<uint8_t>& bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

}  // namespace

void encodeKinoform(std::span<const std::complex<float>> field, std::span<uint8_t> levels) {
  if (levels.size() != field.size())
    throw Error(ErrorKind::Internal, "encodeKinoform: " + std::to_string(levels.size()) + " levels for " +
                                         std::to_string(field.size()) + " samples");
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (size_t i = 0; i < field.size(); ++i) {
    double re = field[i].real(), im = field[i].imag();
    if ((re == 0 && im == 0) || !std::isfinite(re) || !std::isfinite(im)) {
      levels[i] = 0;
      continue;
    }
    double phase = std::atan2(im, re);  // (-π, π]
    if (phase < 0) phase += kTwoPi;     // [0, 2π]: a tiny negative phase may round up to 2π,
    double level = std::round(256.0 * phase / kTwoPi);  // which the mod 256 below maps to 0
    levels[i] = static_cast<uint8_t>(static_cast<int>(level) % 256);
  }
}

std::vector<uint8_t> encodeKinoform(std::span<const std::complex<float>> field) {
  std::vector<uint8_t> levels(field.size());
  encodeKinoform(field, levels);
  return levels;
}

std::string fieldHash(std::span<const std::complex<float>> field) {
  XXH64_hash_t hash;
  if constexpr (std::endian::native == std::endian::little) {
    hash = XXH3_64bits(field.data(), field.size_bytes());
  } else {
    std::vector<uint8_t> bytes = littleEndianBytes(field);
    hash = XXH3_64bits(bytes.data(), bytes.size());
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

std::vector<uint8_t> npyComplex64(std::span<const std::complex<float>> field, int width,
                                  int height) {
  checkShape(field, width, height, "npyComplex64", 0);
  // numpy writes the dict with sorted keys and repr()s, then pads with spaces so that the data
  // starts on a 64-byte boundary (1 to 64 spaces, as numpy's _wrap_header), ending in '\n'.
  std::string header = "{'descr': '<c8', 'fortran_order': False, 'shape': (" +
                       std::to_string(height) + ", " + std::to_string(width) + "), }";
  constexpr size_t kPreamble = 10;  // magic (6), version (2), header length (2)
  constexpr size_t kAlign = 64;
  size_t padding = kAlign - (kPreamble + header.size() + 1) % kAlign;
  header.append(padding, ' ');
  header += '\n';

  std::vector<uint8_t> out = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
  out.push_back(static_cast<uint8_t>(header.size() & 0xff));
  out.push_back(static_cast<uint8_t>(header.size() >> 8));
  out.insert(out.end(), header.begin(), header.end());
  std::vector<uint8_t> data = littleEndianBytes(field);
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

std::vector<uint8_t> pngBytes(std::span<const uint8_t> pixels, int width, int height, int channels) {
  if (width < 1 || height < 1 || (channels != 1 && channels != 3) ||
      pixels.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * size_t(channels)) {
    throw Error(ErrorKind::Internal, "PNG: " + std::to_string(pixels.size()) +
                                         " bytes, expected " + std::to_string(width) + "x" +
                                         std::to_string(height));
  }
  std::vector<uint8_t> png;
  if (stbi_write_png_to_func(appendToVector, &png, width, height, channels, pixels.data(),
                             width * channels) == 0) {
    throw Error(ErrorKind::Internal, "PNG encoding failed for " + std::to_string(width) +
                                         "x" + std::to_string(height));
  }
  return png;
}

std::vector<uint8_t> grayPng(std::span<const uint8_t> pixels, int width, int height) {
  return pngBytes(pixels, width, height, 1);
}

void writeFileAtomically(const std::string& path, std::string_view bytes) {
  PendingFile file{path, bytes};
  writeFilesTogether({&file, 1});
}

void writeGrayPng(const std::string& path, std::span<const uint8_t> pixels, int width, int height) {
  std::vector<uint8_t> png = grayPng(pixels, width, height);
  writeFileAtomically(path, asChars(png));
}

void writePng(const std::string& path, std::span<const uint8_t> pixels, int width, int height,
              int channels) {
  std::vector<uint8_t> png = pngBytes(pixels, width, height, channels);
  writeFileAtomically(path, asChars(png));
}

void writeHologramFiles(const std::string& prefix, std::span<const std::complex<float>> field,
                        int width, int height, const nlohmann::json& metadata) {
  checkShape(field, width, height, "writeHologramFiles");
  if (prefix.empty()) throwInput("output prefix is empty");
  if (!metadata.is_object()) {
    throw Error(ErrorKind::Internal, "writeHologramFiles: metadata is not a JSON object");
  }
  // Everything is encoded before the first byte goes to disk.
  std::vector<uint8_t> npy = npyComplex64(field, width, height);
  std::vector<uint8_t> png = grayPng(encodeKinoform(field), width, height);
  nlohmann::json document = metadata;
  document["field_hash"] = fieldHash(field);
  // A scene path need not be UTF-8; replace, rather than throw on, what JSON cannot hold.
  std::string json = document.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";

  const PendingFile files[] = {
      {prefix + ".npy", asChars(npy)},
      {prefix + ".png", asChars(png)},
      {prefix + ".json", json},
  };
  writeFilesTogether(files);
}

}  // namespace holocast::cgh
