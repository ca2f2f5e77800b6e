// Reading a hologram back (cgh/hologram_input.h): PREFIX.npy or PREFIX.png with its sidecar
// PREFIX.json. The input is the sidecar's text, a NUL byte, then the image file; the image is
// read as .npy when it starts with numpy's magic, else as the .png kinoform. An accepted field
// must be what spec §8 says: W×H finite samples, a positive wavelength and pitch.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

#include "holocast/cgh/hologram_input.h"
#include "tests/fuzz/fuzz_support.h"

using namespace holocast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const size_t split = nul ? size_t(nul - data) : size;
  const std::string_view sidecar(reinterpret_cast<const char*>(data), split);
  const std::span<const uint8_t> image =
      nul ? std::span(data + split + 1, size - split - 1) : std::span<const uint8_t>();
  const bool npy = image.size() >= 6 && std::memcmp(image.data(), "\x93NUMPY", 6) == 0;
  cgh::ComplexField field;
  if (!fuzz::attempt([&] {
        field = cgh::decodeHologram(image, npy ? "fuzz.npy" : "fuzz.png", sidecar, "fuzz.json");
      }))
    return 0;
  fuzz::require(field.width >= 1 && field.height >= 1, "an empty field");
  fuzz::require(field.values.size() == size_t(field.width) * size_t(field.height),
                "the field is not width x height samples");
  fuzz::require(std::isfinite(field.pitch) && field.pitch > 0 && std::isfinite(field.wavelength) &&
                    field.wavelength > 0,
                "the pitch or wavelength is not finite and positive");
  for (const auto& v : field.values)
    fuzz::require(std::isfinite(v.real()) && std::isfinite(v.imag()), "a sample is not finite");
  return 0;
}
