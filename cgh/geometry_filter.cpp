#include "holocast/cgh/geometry_filter.h"

namespace holocast::cgh {

size_t removeTrianglesBehindPlane(SceneGeometry& g) {
  const size_t count = g.triangleCount();
  size_t kept = 0;
  for (size_t t = 0; t < count; ++t) {
    bool behind = g.position[3 * t].z >= 0 && g.position[3 * t + 1].z >= 0 &&
                  g.position[3 * t + 2].z >= 0;
    if (behind) continue;
    if (kept != t) {
      for (int v = 0; v < 3; ++v) {
        g.position[3 * kept + v] = g.position[3 * t + v];
        g.normal[3 * kept + v] = g.normal[3 * t + v];
        g.texcoord[3 * kept + v] = g.texcoord[3 * t + v];
        g.restPosition[3 * kept + v] = g.restPosition[3 * t + v];
      }
      g.material[kept] = g.material[t];
      g.phaseId[kept] = g.phaseId[t];
      g.flags[kept] = g.flags[t];
    }
    ++kept;
  }
  if (kept == count) return 0;
  g.position.resize(3 * kept);
  g.normal.resize(3 * kept);
  g.texcoord.resize(3 * kept);
  g.restPosition.resize(3 * kept);
  g.material.resize(kept);
  g.phaseId.resize(kept);
  g.flags.resize(kept);
  g.bounds = Aabb{};
  for (const auto& p : g.position) g.bounds.grow(p);
  return count - kept;
}

}  // namespace holocast::cgh
