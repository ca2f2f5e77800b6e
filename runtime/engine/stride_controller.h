// --target-fps: picks the densest stride that holds a frame rate on this device, from measured
// times, adapting as it goes.
//
// Model: the hologram pass costs about c · R(s), R(s) = ceil((n - 0)/s)² rays per sample (the
// strided fan), plus a fixed part f per frame (encode, upload, sinks: what overlaps less). Both
// are estimated from every measured frame (exponential averages, so a changing scene or device
// load is followed). The controller chooses the smallest s >= 1 with c·R(s) + f within 90% of the
// period 1/targetFps; it moves to a denser stride only when that one is predicted within 75%
// (hysteresis, no flapping between two strides), and to a sparser one as soon as the current
// one is predicted over the period. s is at most maxStride (the fan's n at most).
// Pure (no clock, no device): tests feed it times.
#pragma once

namespace holocast::engine {

class StrideController {
 public:
  // targetFps > 0, fanN >= 1, 1 <= initial; maxStride 0 means fanN.
  StrideController(double targetFps, int fanN, int initial, int maxStride = 0);

  // A frame was computed at `stride`: its hologram pass took `hologramSeconds`, and the rest of
  // the frame (what does not scale with rays) `fixedSeconds`. Returns the stride for the next
  // frame (possibly the same).
  int observe(int stride, double hologramSeconds, double fixedSeconds);

  int stride() const { return stride_; }
  // The predicted frame time at stride s with the current estimates (0 before any observation).
  double predict(int s) const;
  double period() const { return period_; }
  static double raysPerSample(int fanN, int stride);

 private:
  double period_ = 0;
  int fanN_ = 1, stride_ = 1, maxStride_ = 1;
  double perRay_ = 0, fixed_ = 0;
  bool measured_ = false;
};

}  // namespace holocast::engine
