// The plain seed-method kernel (gpu/shaders/hologram_plain.comp): the baseline that
// `holocast bench --kernels` times the exact kernels against (`--kernel plain`). One invocation
// per sample, float brute force over every triangle for every ray of the strided fan, no BVH,
// no culling; spec §3 shading; float phase. Not exact: its field differs from the double
// reference by a few per cent (the bench prints ‖ΔH‖/‖H‖); never the default.
//
// Work split: every sample runs the same rays against the same triangles, so the host walks
// (rays, triangles) in fixed chunks, one dispatch each, that keep an invocation under
// lavapipe's 65535 loop iterations; the float sums stay on the device between dispatches.
// Its cost is samples × rays × triangles, with nothing to skip.
// Ownership: borrows the VulkanContext. Not thread-safe. Each call returns when its work is done.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

#include "holocast/gpu/compute_kernel.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::gpu {

class PlainPass {
 public:
  PlainPass(VulkanContext& ctx, const cgh::SceneGeometry& geometry);
  ~PlainPass();
  PlainPass(const PlainPass&) = delete;
  PlainPass& operator=(const PlainPass&) = delete;

  // The hologram of `settings`. `sampleLimit` > 0 computes only the first sampleLimit samples
  // (row-major; the rest of the field stays 0): the bench times a large scene on part of the
  // hologram, which is fair for this kernel since every sample costs the same.
  GpuHologram compute(const cgh::HologramSettings& settings, const cgh::Fan& fan,
                      const std::function<void(double)>& progress = {}, size_t sampleLimit = 0);

  uint32_t triangleCount() const { return triangleCount_; }

  // Loop iterations one invocation may spend in a dispatch (lavapipe: below its 65535).
  static uint32_t loopBudget(const DeviceInfo& device);
  // Tests: a smaller budget (at least 8; 0 = the device's) exercises the ray and triangle splits.
  void setLoopBudget(uint32_t budget) { budgetOverride_ = budget; }

 private:
  VulkanContext& ctx_;
  uint32_t triangleCount_ = 0, lightCount_ = 0;
  uint32_t budgetOverride_ = 0;
  Buffer triangles_, normals_, shading_, materials_, texels_, lights_;
  std::unique_ptr<ComputeKernel> kernel_;
};

}  // namespace holocast::gpu
