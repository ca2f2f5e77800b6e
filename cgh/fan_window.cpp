#include "holocast/cgh/fan_window.h"

#include <algorithm>
#include <cmath>

#include "holocast/cgh/hologram_cpu.h"

namespace holocast::cgh {

namespace {

double minSquare(double lo, double hi) {
  return (lo <= 0 && hi >= 0) ? 0.0 : std::min(lo * lo, hi * hi);
}
double maxSquare(double lo, double hi) { return std::max(lo * lo, hi * hi); }

void cosineRange(double lo, double hi, double otherMin2, double otherMax2, double near2,
                 double far2, double& low, double& high) {
  const double bMin = otherMin2 + near2, bMax = otherMax2 + far2;
  low = lo >= 0 ? lo / std::sqrt(lo * lo + bMax) : lo / std::sqrt(lo * lo + bMin);
  high = hi >= 0 ? hi / std::sqrt(hi * hi + bMin) : hi / std::sqrt(hi * hi + bMax);
}

void window(const Fan& fan, double lo, double hi, int offset, int stride, int& first, int& last) {
  const double margin = 1e-12;
  first = int(std::lower_bound(fan.sines.begin(), fan.sines.end(), lo - margin) - fan.sines.begin());
  int past = int(std::upper_bound(fan.sines.begin(), fan.sines.end(), hi + margin) - fan.sines.begin());
  first += ((offset - first) % stride + stride) % stride;
  last = past - 1;
}

}  // namespace

FanWindow fanWindow(const Aabb& bounds, const glm::dvec3& o, const HologramSettings& s,
                    const Fan& fan) {
  FanWindow w;
  if (bounds.empty() || bounds.min.z > 0) return w;
  const double maxZ = std::min(bounds.max.z, 0.0);
  const double x0 = bounds.min.x - o.x, x1 = bounds.max.x - o.x;
  const double y0 = bounds.min.y - o.y, y1 = bounds.max.y - o.y;
  const double near2 = maxZ * maxZ, far2 = bounds.min.z * bounds.min.z;
  double uxLo, uxHi, uyLo, uyHi;
  cosineRange(x0, x1, minSquare(y0, y1), maxSquare(y0, y1), near2, far2, uxLo, uxHi);
  cosineRange(y0, y1, minSquare(x0, x1), maxSquare(x0, x1), near2, far2, uyLo, uyHi);
  window(fan, uxLo, uxHi, s.offsetA, s.stride, w.mFirst, w.mLast);
  window(fan, uyLo, uyHi, s.offsetB, s.stride, w.nFirst, w.nLast);
  return w;
}

uint64_t estimateRaysCast(const Aabb& bounds, const HologramSettings& s, const Fan& fan) {
  const int gx = std::min(s.width, 64), gy = std::min(s.height, 64);
  double total = 0;
  for (int b = 0; b < gy; ++b)
    for (int a = 0; a < gx; ++a) {
      int i = gx == 1 ? s.width / 2 : int(std::lround(double(a) * (s.width - 1) / (gx - 1)));
      int j = gy == 1 ? s.height / 2 : int(std::lround(double(b) * (s.height - 1) / (gy - 1)));
      total += double(fanWindow(bounds, samplePosition(s, i, j), s, fan).rays(s.stride));
    }
  return uint64_t(total / (double(gx) * gy) * double(s.width) * double(s.height));
}

}  // namespace holocast::cgh
