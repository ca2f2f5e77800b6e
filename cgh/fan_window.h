// The window of fan indices whose directions can meet the scene's bounds from one sample: the
// host twin of the culling in gpu/shaders/hologram.comp (same formulas), used to estimate work
// before it starts.
//
// A unit direction's x component is sin θ_m (spec §2), so a ray can meet the box only if
// sin θ_m lies in the range of (q − o).x / |q − o| over the box: exact per axis, because
// x / sqrt(x² + B) is monotonic in x and in B. Only z ≤ 0 counts (rays go toward −z).
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::cgh {

struct FanWindow {
  int mFirst = 0, mLast = -1;  // inclusive fan indices on the stride lattice; empty if last < first
  int nFirst = 0, nLast = -1;
  uint64_t rays(int stride) const {
    if (mLast < mFirst || nLast < nFirst) return 0;
    return uint64_t((mLast - mFirst) / stride + 1) * uint64_t((nLast - nFirst) / stride + 1);
  }
};

FanWindow fanWindow(const Aabb& bounds, const glm::dvec3& origin, const HologramSettings& settings,
                    const Fan& fan);

// Rays the Vulkan pass will cast (evanescent ones included), from the windows of up to 64×64
// samples spread over the hologram, scaled to all samples.
uint64_t estimateRaysCast(const Aabb& bounds, const HologramSettings& settings, const Fan& fan);

}  // namespace holocast::cgh
