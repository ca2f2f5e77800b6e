// The frame loop's hologram work, frame after frame: the scene's changes taken in, the next
// stride offset added to the running mean (spec §6), the mean encoded into the sinks' frame.
// Two places it runs: a Vulkan device (gpu::HologramPass, the device field and the GPU
// encoders: only 8-bit frames cross to the host) or the CPU fast path
// (cgh::computeHologramFastCpu and the CPU encodings, no Vulkan at all: the default where the
// only Vulkan device is a CPU one). Both encode bit for bit as the CPU reference encodings do;
// their fields agree with the double reference to spec §9 (the CPU path's to about 1e-9), so
// their frames differ only at the rare samples within that of a level boundary.
//
// Thread safety: one thread. take() copies (CPU) or uploads (GPU) what it needs before it
// returns, so the caller may pose the scene again while accumulate() and encode() run.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "holocast/anim/animated_scene.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/gpu/hologram_kernel.h"
#include "holocast/gpu/vulkan_context.h"

namespace holocast::engine {

class HologramStage {
 public:
  virtual ~HologramStage() = default;
  // The scene as posed now: `change` says what moved since the last take() (the first take()
  // takes everything, whatever `change` says).
  virtual void take(const cgh::SceneGeometry& geometry, const cgh::Bvh& bvh,
                    const cgh::GeometryChange& change) = 0;
  // Adds the frame at settings' stride offset to the running mean; restart: the mean starts over.
  virtual void accumulate(const cgh::HologramSettings& settings, const cgh::Fan& fan, bool restart) = 0;
  // The mean encoded into `frame` (resized to the sinks' frame): the kinoform, or the SLM's
  // encoding with the hologram in `slot` (cgh::kAllSlots: every slot; the others keep theirs).
  virtual void encode(int slot, std::vector<uint8_t>& frame) = 0;
  virtual std::string device() const = 0;
  virtual std::string kernel() const = 0;
  // A new stream starts: the next take() takes the scene whole.
  virtual void newRun() = 0;
};

// Whether frames take the SLM's encoding (its LUT, carriers or packing); false: the plain
// kinoform of spec §7, which keeps its exact encoder.
bool slmEncoded(const std::optional<cgh::SlmEncoding>& encoding);

// On a Vulkan device, with the hologram kernel given.
std::unique_ptr<HologramStage> makeGpuStage(gpu::VulkanContext& ctx, gpu::HologramKernel kernel,
                                            int width, int height,
                                            const std::optional<cgh::SlmEncoding>& encoding);
// On the CPU fast path, with `threads` workers (0: every hardware thread).
std::unique_ptr<HologramStage> makeFastCpuStage(int width, int height,
                                                const std::optional<cgh::SlmEncoding>& encoding,
                                                unsigned threads = 0);

}  // namespace holocast::engine
