// The chunk structure of a PNG, checked before stb_image decodes it (internal to cgh/: the
// glTF textures, the kinoform and the correction maps). stb_image 2.27 grows its buffer to the
// length an IDAT chunk states before it reads the chunk, so a 200-byte file that states 2 GiB
// has it allocate 2 GiB; a chunk that runs past the end of the file is refused here instead.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace holocast::cgh {

// Empty when every chunk after the 8-byte signature, up to IEND, lies inside `png`; otherwise
// what is wrong, for a "cannot be decoded: ..." message. The signature is the caller's check.
inline std::string pngChunkProblem(std::span<const uint8_t> png) {
  size_t at = 8;
  while (at < png.size()) {
    if (png.size() - at < 12)
      return "truncated PNG (" + std::to_string(png.size() - at) + " bytes of a chunk at byte " +
             std::to_string(at) + ")";
    const uint8_t* p = png.data() + at;
    const uint32_t length =
        uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
    std::string type(reinterpret_cast<const char*>(p + 4), 4);
    for (char& c : type)
      if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) c = '?';
    if (length > png.size() - at - 12)
      return "truncated PNG (chunk " + type + " at byte " + std::to_string(at) + " states " +
             std::to_string(length) + " bytes, " + std::to_string(png.size() - at - 12) +
             " follow)";
    if (type == "IEND") return {};
    at += 12 + size_t(length);
  }
  return "truncated PNG (no IEND chunk)";
}

}  // namespace holocast::cgh
