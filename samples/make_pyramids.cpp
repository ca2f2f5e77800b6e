// make_pyramids OUT.gltf: writes the paper's two-pyramid scene (cgh/scene_builder.h,
// buildPyramidsScene). samples/scenes/pyramids.gltf is this program's output.
#include <cstdio>
#include <exception>
#include <string>

#include "holocast/cgh/error.h"
#include "holocast/cgh/scene_builder.h"

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]).empty() || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: make_pyramids OUT.gltf\n");
    return 2;
  }
  try {
    holocast::cgh::GltfBuilder builder;
    holocast::cgh::buildPyramidsScene(builder);
    builder.write(argv[1]);
  } catch (const holocast::Error& error) {
    std::fprintf(stderr, "make_pyramids: error: %s\n", error.what());
    return error.exitStatus();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "make_pyramids: error: %s\n", error.what());
    return 1;
  }
  return 0;
}
