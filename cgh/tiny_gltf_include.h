// tinygltf's header (Debian's libtinygltf-dev: the implementation is in libtinygltf.so), with the
// warnings its own code raises under -Wextra silenced for this include only.
#pragma once

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
