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

// The arithmetic of a kernel's exact path (docs/precision.md):
//  Float64:    double, as the CPU reference (needs the device's shaderFloat64);
//  FloatFloat: float-float pairs (48-bit significands), the same shader source compiled with
//              HOLOCAST_FP64=0, for devices without shaderFloat64 or with HOLOCAST_NO_FP64 set;
//  Auto:       Float64 where the context may use double (DeviceInfo::float64), else FloatFloat.
enum class KernelPrecision { Auto, Float64, FloatFloat };
const char* precisionName(KernelPrecision precision);  // "fp64", "float-float", "auto"

}  // namespace holocast::gpu
