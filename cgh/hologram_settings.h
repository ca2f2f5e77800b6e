// What one hologram computation needs besides the scene: SLM, fan, quality, phase, shading.
// spec §2 (fan), §3 (shading), §5 (phase), §6 (stride). All lengths in metres, angles in radians.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace holocast::cgh {

enum class PhaseField { Lattice, Zero };

// spec §5b: where a ray's point source sits. Hit: at the ray's hit point (the paper's model).
// Cell: at the centre of the phase-lattice cell that the ray hit, taken on the hit triangle's
// plane in the current pose; the ray decides visibility and picks the cell.
enum class SourceModel { Hit, Cell };

// `--source auto`: the paper's model at full quality, the cell model at every stride above 1,
// where it still forms an image (docs/phase-field.md has the measurements).
inline SourceModel defaultSource(int stride) { return stride > 1 ? SourceModel::Cell : SourceModel::Hit; }

struct HologramSettings {
  int width = 1920;                 // samples
  int height = 1080;
  double pitch = 8e-6;              // metres
  double wavelength = 635e-9;       // metres
  double thetaStep = 0.01 * 3.14159265358979323846 / 180.0;  // radians (the paper's 0.01°)
  int stride = 10;                  // spec §6: interactive
  int offsetA = 0, offsetB = 0;     // stride offset, 0 <= a, b < stride
  PhaseField phaseField = PhaseField::Lattice;
  double phaseCell = 0;             // metres; 0 = auto (docs/phase-field.md)
  SourceModel source = SourceModel::Hit;  // spec §5b
  // The scene's distance for `--phase-cell auto` with `--source cell` (spec §5b: the cell is the
  // strided fan's hit spacing there, distance · stride · Δθ). Metres; 0 = unknown: the callers
  // that build the geometry set it from its bounds (cgh::cellReferenceDistance).
  double cellDistance = 0;
  uint32_t seed = 1;
  double ka = 0.2, kd = 0.8, ambient = 1.0;
  double tMin = 0;                  // hits need t > tMin (metres)
};

// The fan of spec §2, derived and validated.
struct Fan {
  double thetaMax = 0;           // asin(λ / 2p)
  int n = 0;                     // rays per axis of the full fan
  std::vector<double> sines;     // sin θ_m, m = 0 .. n-1
  double weight = 0;             // s² Δθ² (spec §4, §6)
  double phaseCell = 0;          // resolved cell size
};

// The strided fan's rays per axis from offset a (spec §6): m = a, a + s, … < N, that is
// ⌈(N − a)/s⌉; and per sample, both axes, before evanescent directions are left out.
inline int stridedRaysPerAxis(int n, int offset, int stride) {
  return n > offset ? (n - 1 - offset) / stride + 1 : 0;
}
inline uint64_t stridedRaysPerSample(const HologramSettings& s, const Fan& fan) {
  return uint64_t(stridedRaysPerAxis(fan.n, s.offsetA, s.stride)) *
         uint64_t(stridedRaysPerAxis(fan.n, s.offsetB, s.stride));
}

// Validates the settings (spec §10: λ/2p ≥ 1, non-positive sizes, pitch or step, stride 0, offset
// out of range, N < 1) and throws Error(Usage) naming the option at fault.
Fan makeFan(const HologramSettings& settings);

// The cell of `--phase-cell auto` (settings.phaseCell == 0): the pitch for `--source hit`;
// for `cell`, cellDistance · stride · Δθ (at least the pitch), or the pitch if cellDistance is 0.
double autoPhaseCell(const HologramSettings& settings);

}  // namespace holocast::cgh
