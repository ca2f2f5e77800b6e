// The stiffness suite's cases (holocast check-numerics, spec §9): small scenes and holograms in
// the hologram frame, each chosen to stress one thing (distance, wavelength, pitch, fan size,
// grazing or degenerate triangles, huge or tiny geometry, geometry at or across the hologram
// plane), with the samples to trace ray by ray. The runner and the comparisons are
// runtime/cli/check_numerics.h; the cases are plain data any backend can be held to.
// Units: SI throughout (metres, radians).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::cgh {

constexpr double kNumericsTolerance = 1e-4;  // spec §9

enum class NumericsSize { Quick, Default };

// One case: a scene in the hologram frame, the settings, and the samples traced ray by ray.
struct NumericsCase {
  std::string name;      // e.g. "distance-1m"
  std::string stresses;  // one line: what the case stresses
  double distance = 0;   // nominal distance of the object's nearest surface, metres
  SceneGeometry geometry;
  HologramSettings settings;
  std::vector<std::array<int, 2>> traced;  // samples (i, j) compared ray by ray
};

// The suite's cases at the given size, in table order.
std::vector<NumericsCase> numericsCases(NumericsSize size);
// The names only (cheap: no geometry), in the same order.
std::vector<std::string> numericsCaseNames();

}  // namespace holocast::cgh
