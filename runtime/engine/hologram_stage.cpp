// See runtime/engine/hologram_stage.h.
#include "holocast/runtime/engine/hologram_stage.h"

#include <algorithm>
#include <complex>
#include <thread>

#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_fast_cpu.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/gpu/device_field.h"
#include "holocast/gpu/encode_pass.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/gpu/slm_encode_pass.h"

namespace holocast::engine {

bool slmEncoded(const std::optional<cgh::SlmEncoding>& e) {
  return e && !(e->plainKinoform() && e->packing.kind == cgh::PackingKind::Gray8);
}

namespace {

class GpuStage : public HologramStage {
 public:
  GpuStage(gpu::VulkanContext& ctx, gpu::HologramKernel kernel, int width, int height,
           const std::optional<cgh::SlmEncoding>& encoding)
      : ctx_(ctx), kernel_(kernel), field_(ctx, width, height) {
    if (slmEncoded(encoding)) slm_.emplace(ctx, *encoding);
    else kinoform_.emplace(ctx, width, height);
  }
  void take(const cgh::SceneGeometry& g, const cgh::Bvh& bvh, const cgh::GeometryChange& change) override {
    if (!pass_) {
      pass_ = std::make_unique<gpu::HologramPass>(ctx_, g, bvh, kernel_);
      return;
    }
    cgh::GeometryChange c = change;
    if (!taken_) c.positions = c.normals = c.nodes = c.lights = c.topology = true;
    if (c.any()) pass_->update(g, bvh, c);
    taken_ = true;
  }
  void accumulate(const cgh::HologramSettings& s, const cgh::Fan& fan, bool restart) override {
    pass_->accumulate(s, fan, field_, restart);
  }
  void encode(int slot, std::vector<uint8_t>& frame) override {
    if (slm_) slm_->encode(field_.mean(), slot, frame);
    else kinoform_->encode(field_.mean(), frame);
  }
  std::string device() const override { return ctx_.info().name; }
  std::string kernel() const override { return gpu::kernelName(kernel_); }
  // A new run takes the scene whole again: the pass holds what the last run's posing left.
  void newRun() override { taken_ = !pass_; }

 private:
  gpu::VulkanContext& ctx_;
  gpu::HologramKernel kernel_;
  gpu::DeviceField field_;
  std::optional<gpu::KinoformEncoder> kinoform_;
  std::optional<gpu::SlmEncoder> slm_;
  std::unique_ptr<gpu::HologramPass> pass_;
  bool taken_ = true;  // the pass's construction took the first scene whole
};

class FastCpuStage : public HologramStage {
 public:
  FastCpuStage(int width, int height, const std::optional<cgh::SlmEncoding>& encoding, unsigned threads)
      : width_(width), height_(height), sum_(size_t(width) * size_t(height)), mean_(sum_.size()) {
    if (slmEncoded(encoding)) {
      encoding_ = *encoding;
      levels_.resize(sum_.size());
      frame_.assign(encoding_->frameBytes(), 0);
    }
    options_.threads = threads ? threads : std::clamp(std::thread::hardware_concurrency(), 1u, 64u);
  }
  // The posing thread changes the scene while the frame is computed: the stage keeps its own
  // copy, taken when something moved (what a device upload is to the GPU stage).
  void take(const cgh::SceneGeometry& g, const cgh::Bvh& bvh, const cgh::GeometryChange& change) override {
    if (!taken_ || change.any()) {
      geometry_ = g;
      bvh_ = bvh;
      taken_ = true;
    }
  }
  void accumulate(const cgh::HologramSettings& s, const cgh::Fan& fan, bool restart) override {
    if (s.width != width_ || s.height != height_)
      throw Error(ErrorKind::Internal, "FastCpuStage: the settings' size is not the stage's");
    const cgh::FastCpuHologram h = cgh::computeHologramFastCpu(geometry_, bvh_, s, fan, {}, options_);
    if (restart || accumulated_ == 0) {
      std::copy(h.field.begin(), h.field.end(), sum_.begin());
      accumulated_ = 0;
    } else {
      for (size_t k = 0; k < sum_.size(); ++k) sum_[k] += h.field[k];
    }
    ++accumulated_;
    const double n = double(accumulated_);
    for (size_t k = 0; k < sum_.size(); ++k)
      mean_[k] = std::complex<float>(float(sum_[k].real() / n), float(sum_[k].imag() / n));
  }
  void encode(int slot, std::vector<uint8_t>& frame) override {
    if (!encoding_) {
      frame.resize(mean_.size());
      cgh::encodeKinoform(mean_, frame);
      return;
    }
    cgh::encodeLevels(*encoding_, mean_, levels_);
    cgh::packLevels(encoding_->packing, levels_, encoding_->width, slot, frame_);
    frame.assign(frame_.begin(), frame_.end());
  }
  std::string device() const override {
    return "cpu-fast (" + std::to_string(options_.threads) + " threads)";
  }
  std::string kernel() const override { return "fast-cpu"; }
  void newRun() override { taken_ = false; }

 private:
  int width_, height_;
  cgh::FastCpuOptions options_;
  cgh::SceneGeometry geometry_;
  cgh::Bvh bvh_;
  bool taken_ = false;
  int accumulated_ = 0;
  std::vector<std::complex<double>> sum_;
  std::vector<std::complex<float>> mean_;
  std::optional<cgh::SlmEncoding> encoding_;  // an SLM's encoding (else the kinoform)
  std::vector<uint16_t> levels_;
  std::vector<uint8_t> frame_;                // the SLM's frame: other slots keep their holograms
};

}  // namespace

std::unique_ptr<HologramStage> makeGpuStage(gpu::VulkanContext& ctx, gpu::HologramKernel kernel,
                                            int width, int height,
                                            const std::optional<cgh::SlmEncoding>& encoding) {
  return std::make_unique<GpuStage>(ctx, kernel, width, height, encoding);
}

std::unique_ptr<HologramStage> makeFastCpuStage(int width, int height,
                                                const std::optional<cgh::SlmEncoding>& encoding,
                                                unsigned threads) {
  return std::make_unique<FastCpuStage>(width, height, encoding, threads);
}

}  // namespace holocast::engine
