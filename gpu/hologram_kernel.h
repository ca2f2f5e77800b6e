// Which kernel computes the hologram (gpu::HologramPass). A small header of its own, so that the
// engine's settings and the command line can name a kernel without the pass's header.
#pragma once

namespace holocast::gpu {

// The hologram kernel a pass runs (cli::Kernel is the command line's choice, Auto included).
//  PerRay:   gpu/shaders/hologram.comp, one invocation per sample, a BVH traversal per ray.
//  Coherent: gpu/shaders/hologram_coherent.comp, direction-major over 16x16 tiles, a float
//            filter in front of the reference's double test (docs/precision.md). Same field.
//  Plain:    the seed method written plainly (the bench's baseline): not provided by
//            HologramPass; asking it for Plain throws Error(Usage).
enum class HologramKernel { PerRay, Coherent, Plain };
const char* kernelName(HologramKernel kernel);  // "per-ray", "coherent", "plain"

}  // namespace holocast::gpu
