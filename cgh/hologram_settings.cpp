#include "holocast/cgh/hologram_settings.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "holocast/cgh/error.h"
#include "holocast/cgh/units.h"

namespace holocast::cgh {

namespace {
bool finitePositive(double v) { return std::isfinite(v) && v > 0; }
}  // namespace

double autoPhaseCell(const HologramSettings& s) {
  // hit: the pitch (docs/phase-field.md). cell: the strided fan's hit spacing at the scene's
  // distance, so that a sample sees each cell along about one ray (spec §5b); never below the
  // pitch, the smallest grain the SLM can resolve.
  if (s.source == SourceModel::Cell && s.cellDistance > 0)
    return std::max(s.pitch, s.cellDistance * double(s.stride) * s.thetaStep);
  return s.pitch;
}

Fan makeFan(const HologramSettings& s) {
  if (s.width <= 0 || s.height <= 0) throwUsage("--size: width and height must be positive");
  if (!finitePositive(s.pitch)) throwUsage("--pitch: must be a positive length");
  if (!finitePositive(s.wavelength)) throwUsage("--wavelength: must be a positive length");
  if (!finitePositive(s.thetaStep)) throwUsage("--theta-step: must be a positive angle");
  if (s.stride < 1) throwUsage("--stride: must be at least 1");
  if (s.offsetA < 0 || s.offsetB < 0 || s.offsetA >= s.stride || s.offsetB >= s.stride) {
    std::ostringstream m;
    m << "--offset: " << s.offsetA << "," << s.offsetB << " is outside [0, " << s.stride
      << ") for stride " << s.stride;
    throwUsage(m.str());
  }
  if (!(std::isfinite(s.ka) && s.ka >= 0)) throwUsage("--ka: must be a finite number >= 0");
  if (!(std::isfinite(s.kd) && s.kd >= 0)) throwUsage("--kd: must be a finite number >= 0");
  if (!(std::isfinite(s.tMin) && s.tMin >= 0)) throwUsage("t-min: must be >= 0");
  if (s.phaseCell != 0 && !finitePositive(s.phaseCell))
    throwUsage("--phase-cell: must be a positive length");

  const double sinMax = s.wavelength / (2.0 * s.pitch);
  if (!(sinMax < 1.0)) {
    std::ostringstream m;
    m << "--wavelength/--pitch: lambda/(2p) = " << sinMax << " >= 1 ("
      << formatLength(s.wavelength) << " over " << formatLength(s.pitch)
      << "): the SLM has no diffraction angle (SPEC 2)";
    throwUsage(m.str());
  }
  Fan fan;
  fan.thetaMax = std::asin(sinMax);
  const double rays = std::floor(2.0 * fan.thetaMax / s.thetaStep);
  if (rays < 1) {
    std::ostringstream m;
    m << "--theta-step: " << formatAngle(s.thetaStep) << " is wider than the fan 2*theta_max = "
      << formatAngle(2 * fan.thetaMax) << ": no ray to cast";
    throwUsage(m.str());
  }
  if (rays > 1 << 20) {
    std::ostringstream m;
    m << "--theta-step: " << formatAngle(s.thetaStep) << " gives " << rays
      << " rays per axis (more than 2^20)";
    throwUsage(m.str());
  }
  fan.n = static_cast<int>(rays);
  fan.sines.resize(fan.n);
  const double centre = (fan.n - 1) / 2.0;
  for (int m = 0; m < fan.n; ++m) fan.sines[m] = std::sin((m - centre) * s.thetaStep);
  fan.weight = double(s.stride) * double(s.stride) * s.thetaStep * s.thetaStep;
  fan.phaseCell = s.phaseCell > 0 ? s.phaseCell : autoPhaseCell(s);
  return fan;
}

}  // namespace holocast::cgh
