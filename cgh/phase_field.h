// spec §5: the surface-fixed random initial phase.
// A 3-D lattice of cubic cells of size `cell` over rest-pose object-space positions; each cell
// holds a phase uniform in [0, 2π) drawn from (seed, phaseId, cell) by an integer hash, so the
// CPU and GPU paths (gpu/shaders/hologram.comp, same constants) draw identical phases.
// The hash is Chris Wellons' "lowbias32" integer mixer, chained over the five keys.
#pragma once

#include <cmath>
#include <cstdint>

namespace holocast::cgh {

constexpr uint32_t lowbias32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// Cell coordinate of one axis: floor(p / cell), clamped to the int32 range, as uint32.
inline uint32_t phaseCellIndex(double p, double cell) {
  double c = std::floor(p / cell);
  if (!(c > -2147483648.0)) c = -2147483648.0;  // also catches NaN
  if (c > 2147483647.0) c = 2147483647.0;
  return static_cast<uint32_t>(static_cast<int32_t>(c));
}

constexpr uint32_t phaseHash(uint32_t seed, uint32_t phaseId, uint32_t cx, uint32_t cy,
                             uint32_t cz) {
  uint32_t h = lowbias32(seed ^ 0x9e3779b9U);
  h = lowbias32(h ^ phaseId);
  h = lowbias32(h ^ cx);
  h = lowbias32(h ^ cy);
  h = lowbias32(h ^ cz);
  return h;
}

// The phase in cycles, in [0, 1): 24 random bits, exact in float and double.
inline double phaseCycles(uint32_t seed, uint32_t phaseId, double x, double y, double z,
                          double cell) {
  uint32_t h = phaseHash(seed, phaseId, phaseCellIndex(x, cell), phaseCellIndex(y, cell),
                         phaseCellIndex(z, cell));
  return static_cast<double>(h >> 8) * (1.0 / 16777216.0);
}

}  // namespace holocast::cgh
