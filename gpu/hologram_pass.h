// The Vulkan hologram pass: uploads a SceneGeometry and its BVH once, then computes holograms
// (SPEC §2–§6) with gpu/shaders/hologram.comp.
//
// Tiles: the hologram is computed in bands of rows, each one dispatch, so that (a) the output of
// a band stays within the device's maxStorageBufferRange (lavapipe: 128 MiB) and (b) a dispatch
// lasts a fraction of a second (progress, ETA, no driver watchdog). Band heights adapt to the
// measured speed; results do not depend on them (each sample is summed by one invocation).
// Variants: specialization constants drop texture, point-light, vertex-normal and phase-lattice
// code for scenes and settings that do not need them.
// Ownership: borrows the VulkanContext (must outlive the pass). Not thread-safe.
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "gpu/vulkan_context.h"
#include "runtime/bvh.h"
#include "runtime/hologram_settings.h"
#include "runtime/scene_geometry.h"

namespace holocast::gpu {

struct GpuHologram {
  int width = 0, height = 0;
  std::vector<std::complex<float>> field;  // row-major, row 0 at the top
  uint64_t raysCast = 0, raysHit = 0;
  uint64_t raysNear = 0;  // nearest hits within one wavelength: dropped (docs/precision.md)
  int tiles = 0;
  int dispatches = 0;  // tiles times the passes their loop budget needed
  bool culled = false;  // rays outside the scene bounds' directions were skipped
};

// Which shader features a scene uses (issue 2: leave out what a scene does not need).
struct SceneFeatures {
  bool textures = false;
  bool pointLights = false;
  bool vertexNormals = false;
};
SceneFeatures sceneFeatures(const runtime::SceneGeometry& geometry);

class HologramPass {
 public:
  // Throws Error(Device) when the BVH is deeper than the shader's stack (HC_BVH_STACK).
  HologramPass(VulkanContext& ctx, const runtime::SceneGeometry& geometry, const runtime::Bvh& bvh);
  ~HologramPass();
  HologramPass(const HologramPass&) = delete;
  HologramPass& operator=(const HologramPass&) = delete;

  // progress(fraction of rows done) is called after each tile. `maxTileRows` > 0 caps the band
  // height (tests use it to exercise tiling).
  GpuHologram compute(const runtime::HologramSettings& settings, const runtime::Fan& fan,
                      const std::function<void(double)>& progress = {}, int maxTileRows = 0);

  // Every ray of sample (i, j), in the strided fan's order (n outer, m inner) and without culling:
  // what holocast check-numerics compares ray by ray with the CPU reference.
  std::vector<RayRecord> traceSample(const runtime::HologramSettings& settings,
                                     const runtime::Fan& fan, int i, int j);

  const SceneFeatures& features() const { return features_; }

 private:
  struct Dump {
    int column = 0, row = 0;
    std::vector<RayRecord>* records = nullptr;
  };
  GpuHologram run(const runtime::HologramSettings& settings, const runtime::Fan& fan,
                  const std::function<void(double)>& progress, int maxTileRows, const Dump* dump);
  VkPipeline pipeline(bool phaseLattice, bool rayDump);

  VulkanContext& ctx_;
  SceneFeatures features_;
  runtime::Aabb bounds_;
  uint32_t triangleCount_ = 0, nodeCount_ = 0, lightCount_ = 0;
  Buffer nodes_, positions_, shading_, materials_, texels_, lights_;
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  std::map<int, VkPipeline> pipelines_;
};

// Depth of the tree (root = 1).
int bvhDepth(const runtime::Bvh& bvh);

}  // namespace holocast::gpu
