// holocast as a library: a scene's hologram as a complex field on the CPU, then three frames of
// its animation streamed through Vulkan to a files sink. Usage: consumer SCENE.gltf OUT_DIR
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "holocast/anim/animated_scene.h"
#include "holocast/anim/scene_posing.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_fast_cpu.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/device/sink.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/engine/frame_loop.h"

int main(int argc, char** argv) try {
  using namespace holocast;
  if (argc != 3) return std::fprintf(stderr, "usage: consumer SCENE.gltf OUT_DIR\n"), 2;
  cgh::HologramSettings s;  // SI units: metres, radians
  s.width = 128, s.height = 96, s.stride = 10;
  const cgh::SceneGeometry g = anim::buildSceneGeometry(cgh::importGltf(argv[1]), {});
  s.cellDistance = cgh::cellReferenceDistance(g.bounds);
  const cgh::FastCpuHologram h = cgh::computeHologramFastCpu(g, cgh::buildBvh(g.position), s, cgh::makeFan(s));
  double power = 0;
  for (const std::complex<double>& v : h.field) power += std::norm(v);
  std::printf("field %dx%d, %llu rays hit, mean |H|^2 %.3g\n", h.width, h.height,
              (unsigned long long)h.raysHit, power / double(h.field.size()));

  anim::AnimatedScene scene(cgh::importGltf(argv[1]), {});
  gpu::VulkanContext ctx("", false);
  device::FilesSink files(argv[2]);
  engine::StreamSettings st;
  st.hologram = s, st.fps = 30, st.frames = 3;
  const engine::StreamSummary run = engine::runFrameLoop(scene, ctx, st, {&files});
  std::printf("streamed %llu frames on %s to %s\n", (unsigned long long)run.frames,
              run.device.c_str(), argv[2]);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "consumer: %s\n", e.what());
  return 1;
}
