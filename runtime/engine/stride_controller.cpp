#include "holocast/runtime/engine/stride_controller.h"

#include <algorithm>
#include <cmath>

#include "holocast/cgh/error.h"

namespace holocast::engine {

namespace {
constexpr double kAverage = 0.3;   // weight of the newest measurement
constexpr double kFill = 0.9;      // of the period the choice may use
constexpr double kDenser = 0.75;   // a denser stride must be predicted within this much
}  // namespace

StrideController::StrideController(double targetFps, int fanN, int initial, int maxStride)
    : fanN_(std::max(1, fanN)) {
  if (!(targetFps > 0) || !std::isfinite(targetFps))
    throwUsage("--target-fps: must be a positive rate");
  period_ = 1.0 / targetFps;
  maxStride_ = maxStride > 0 ? std::min(maxStride, fanN_) : fanN_;
  stride_ = std::clamp(initial, 1, maxStride_);
}

double StrideController::raysPerSample(int fanN, int stride) {
  const double perAxis = std::ceil(double(fanN) / double(std::max(1, stride)));
  return perAxis * perAxis;
}

double StrideController::predict(int s) const {
  if (!measured_) return 0;
  return perRay_ * raysPerSample(fanN_, s) + fixed_;
}

int StrideController::observe(int stride, double hologramSeconds, double fixedSeconds) {
  const double perRay = std::max(0.0, hologramSeconds) / raysPerSample(fanN_, stride);
  const double fixed = std::max(0.0, fixedSeconds);
  if (!measured_) {
    perRay_ = perRay;
    fixed_ = fixed;
    measured_ = true;
  } else {
    perRay_ += kAverage * (perRay - perRay_);
    fixed_ += kAverage * (fixed - fixed_);
  }
  // The densest stride predicted within the fill of the period (the sparsest if none is).
  int best = maxStride_;
  for (int s = 1; s <= maxStride_; ++s)
    if (predict(s) <= kFill * period_) {
      best = s;
      break;
    }
  if (best < stride_) {
    if (predict(best) <= kDenser * period_) stride_ = best;
    else if (stride_ > 1 && predict(stride_ - 1) <= kDenser * period_) stride_ = stride_ - 1;
  } else if (best > stride_ && predict(stride_) > period_) {
    stride_ = best;
  }
  return stride_;
}

}  // namespace holocast::engine
