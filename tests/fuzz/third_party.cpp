// tinygltf's and stb_image's implementations, compiled into the fuzz targets so that coverage
// and ASan reach into them (tests/fuzz/CMakeLists.txt says why). The headers are Debian's, the
// same that libtinygltf.so and libstb were built from.
#define TINYGLTF_IMPLEMENTATION
#define STB_IMAGE_IMPLEMENTATION
#include <tiny_gltf.h>
