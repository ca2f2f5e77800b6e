#include "holocast/anim/scene_posing.h"
#include "holocast/runtime/cli/report_command.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "holocast/anim/animated_scene.h"
#include "holocast/anim/pose.h"
#include "holocast/gpu/propagation_pass.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/fan_window.h"
#include "holocast/cgh/geometry_filter.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/image_quality.h"
#include "holocast/cgh/plot.h"
#include "holocast/cgh/progress.h"
#include "holocast/cgh/reconstruction.h"
#include "holocast/cgh/units.h"
#include "holocast/cgh/statistics.h"

namespace holocast::cli {

ReportOptions::ReportOptions() {
  render.size = "128x96";
  render.thetaStep = "0.05deg";
  render.quality.clear();  // the report sweeps its own strides; --quality is refused
}

namespace {

using clock_type = std::chrono::steady_clock;
using Field32 = std::vector<std::complex<float>>;
using Field64 = std::vector<std::complex<double>>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Object {
  uint32_t id = 0;  // SceneGeometry::phaseId
  std::string name;
  size_t triangles = 0;
  cgh::Aabb bounds;
  double depth = 0;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // image pixels [x0, x1) × [y0, y1)
};

struct Density {
  int stride = 1;
  double thetaStep = 0;
  cgh::SourceModel source = cgh::SourceModel::Hit;  // spec §5b
  double phaseCell = 0;    // the cell it was rendered with (metres)
  int fanN = 0;
  int raysPerAxis = 0;
  bool reference = false;  // stride 1 at the finest theta step
  bool full = false;       // stride 1 at --theta-step (the progressive curve's limit)
  uint64_t raysCast = 0, raysHit = 0;
  std::vector<double> seconds;
  double medianSeconds = 0;
  std::vector<double> recon;  // per object
  double reconMean = kNaN;
  std::vector<double> shape;  // per object, each image scaled to unit mean first
  double shapeMean = kNaN;
  double fieldError = kNaN;
  double numericalError = kNaN;  // NaN: not measured (--backend cpu)
  double cpuSeconds = kNaN;
  // Image quality against the true image (cgh/image_quality.h), per object and the mean.
  std::vector<double> quality, qualityError;
  double qualityMean = kNaN, qualityErrorMean = kNaN;
};

struct ProgressivePoint {
  int k = 0, a = 0, b = 0;
  double seconds = 0, elapsed = 0;
  double fieldError = kNaN;
  std::vector<double> recon;  // per object; empty where not reconstructed
  double reconMean = kNaN;
  std::vector<double> shape;
  double shapeMean = kNaN;
  std::vector<double> quality;  // per object; empty where not reconstructed
  double qualityMean = kNaN;
};

const char* sourceName(cgh::SourceModel m) {
  return m == cgh::SourceModel::Cell ? "cell" : "hit";
}

using cgh::median;

double meanOf(const std::vector<double>& v) {
  double sum = 0;
  size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  return n ? sum / double(n) : kNaN;
}

int raysPerAxis(int n, int stride) { return cgh::stridedRaysPerAxis(n, 0, stride); }

// The scene as runRender places it (same import, pose, fit and plane filter), cut into objects.
std::vector<Object> sceneObjects(const RenderRequest& q, const cgh::Fan& fan,
                                 cgh::Aabb& sceneBounds, std::vector<std::string>& notes) {
  cgh::Scene scene = cgh::importGltf(q.scenePath);
  anim::PlacementOptions placement = q.placement;
  placement.fitHalfAngle = fan.thetaMax;
  cgh::Aabb fitReference;
  if (placement.fitDistance > 0 && !anim::selectAnimations(scene, q.animation).empty()) {
    fitReference = anim::fitReferenceBounds(scene, q.animation, placement);
    placement.fitReference = &fitReference;
  }
  anim::poseScene(scene, q.timeSeconds, q.animation);
  cgh::SceneGeometry g = anim::buildSceneGeometry(scene, placement);
  std::map<uint32_t, std::string> names;
  for (const cgh::GeometryInstance& inst : g.instances)
    if (inst.triangleCount > 0 && inst.firstTriangle < g.phaseId.size() &&
        inst.node < scene.nodes.size())
      names.emplace(g.phaseId[inst.firstTriangle], scene.nodes[inst.node].name);
  cgh::removeTrianglesBehindPlane(g);
  sceneBounds = g.bounds;

  std::map<uint32_t, Object> byId;
  for (size_t t = 0; t < g.triangleCount(); ++t) {
    Object& o = byId[g.phaseId[t]];
    o.id = g.phaseId[t];
    ++o.triangles;
    for (size_t v = 0; v < 3; ++v) o.bounds.grow(g.position[3 * t + v]);
  }
  const auto& s = q.settings;
  const double p = s.pitch, cw = 0.5 * (s.width - 1), ch = 0.5 * (s.height - 1);
  // Pixel index ranges as doubles, clamped before the conversion to int.
  auto lowIndex = [](double v, int n) {
    return int(std::clamp(std::ceil(v - 1e-9), -1.0, double(n)));
  };
  auto highIndex = [](double v, int n) {
    return int(std::clamp(std::floor(v + 1e-9), -1.0, double(n)));
  };
  std::vector<Object> objects;
  for (auto& [id, o] : byId) {
    auto it = names.find(id);
    o.name = it != names.end() && !it->second.empty() ? it->second : "object " + std::to_string(id);
    o.depth = -o.bounds.centre().z;
    if (!(o.depth > 0)) {
      notes.push_back(o.name + ": its centre is not in front of the hologram; not measured");
      continue;
    }
    int i0 = lowIndex(o.bounds.min.x / p + cw, s.width),
        i1 = highIndex(o.bounds.max.x / p + cw, s.width);
    int j0 = lowIndex(ch - o.bounds.max.y / p, s.height),
        j1 = highIndex(ch - o.bounds.min.y / p, s.height);
    // Narrower than a pixel: the pixel nearest to its centre.
    if (i0 > i1)
      i0 = i1 = int(std::clamp(std::round(o.bounds.centre().x / p + cw), -1.0, double(s.width)));
    if (j0 > j1)
      j0 = j1 = int(std::clamp(std::round(ch - o.bounds.centre().y / p), -1.0, double(s.height)));
    i0 = std::max(i0, 0);
    j0 = std::max(j0, 0);
    i1 = std::min(i1, s.width - 1);
    j1 = std::min(j1, s.height - 1);
    if (i0 > i1 || j0 > j1) {
      notes.push_back(o.name + ": its image lies outside the hologram window; not measured");
      continue;
    }
    o.x0 = i0;
    o.y0 = j0;
    o.x1 = i1 + 1;
    o.y1 = j1 + 1;
    objects.push_back(o);
  }
  return objects;
}

// The progress of the whole sweep: each render is planned with an estimate of its seconds; as
// renders finish, the estimates of each backend are scaled by what was measured, so the bar's
// fraction (and its ETA) follow the device's real speed.
class SweepProgress {
 public:
  explicit SweepProgress(bool enabled) : bar_("report", enabled) {}
  void plan(bool cpu, double estimate) { jobs_.push_back({cpu, estimate}); }
  double plannedSeconds() const {
    double sum = 0;
    for (const Job& j : jobs_) sum += j.estimate;
    return sum;
  }
  size_t plannedRenders() const { return jobs_.size(); }
  void start() { start_ = clock_type::now(); }
  void finished(double wallSeconds) {
    if (next_ < jobs_.size()) {
      const Job& j = jobs_[next_++];
      actual_[j.cpu] += wallSeconds;
      estimated_[j.cpu] += j.estimate;
    }
    const double elapsed = std::chrono::duration<double>(clock_type::now() - start_).count();
    double remaining = 0;
    for (size_t k = next_; k < jobs_.size(); ++k)
      remaining += jobs_[k].estimate * ratio(jobs_[k].cpu);
    bar_.update(elapsed + remaining > 0 ? elapsed / (elapsed + remaining) : 1.0);
  }
  void finish() { bar_.finish(); }

 private:
  struct Job {
    bool cpu;
    double estimate;
  };
  double ratio(bool cpu) const {
    if (estimated_[cpu] > 0) return actual_[cpu] / estimated_[cpu];
    if (estimated_[!cpu] > 0) return actual_[!cpu] / estimated_[!cpu];
    return 1.0;
  }
  cgh::ProgressBar bar_;
  std::vector<Job> jobs_;
  size_t next_ = 0;
  double actual_[2] = {0, 0}, estimated_[2] = {0, 0};
  clock_type::time_point start_ = clock_type::now();
};

RenderResult timedRender(const RenderRequest& q, SweepProgress& progress) {
  const auto t0 = clock_type::now();
  RenderResult r = runRender(q);
  progress.finished(std::chrono::duration<double>(clock_type::now() - t0).count());
  return r;
}

cgh::ComplexField toField(const Field32& f, const cgh::HologramSettings& s) {
  cgh::ComplexField c;
  c.width = s.width;
  c.height = s.height;
  c.pitch = s.pitch;
  c.wavelength = s.wavelength;
  c.values.assign(f.begin(), f.end());
  return c;
}

cgh::ComplexField toField(const Field64& f, double scale, const cgh::HologramSettings& s) {
  cgh::ComplexField c;
  c.width = s.width;
  c.height = s.height;
  c.pitch = s.pitch;
  c.wavelength = s.wavelength;
  c.values.resize(f.size());
  for (size_t k = 0; k < f.size(); ++k) c.values[k] = f[k] * scale;
  return c;
}

// Per object: the intensity inside its image, averaged over the holograms (speckle).
using ObjectImages = std::vector<std::vector<double>>;

ObjectImages averagedImages(const std::vector<cgh::ComplexField>& holograms,
                            const std::vector<Object>& objects,
                            const cgh::Propagator& propagate) {
  ObjectImages images(objects.size());
  for (size_t o = 0; o < objects.size(); ++o)
    images[o].assign(size_t(objects[o].x1 - objects[o].x0) * size_t(objects[o].y1 - objects[o].y0),
                     0.0);
  const cgh::Pupil whole{};  // radius 0: the whole aperture
  for (const cgh::ComplexField& h : holograms) {
    // Objects at the same depth share one propagation.
    std::map<double, std::vector<double>> byDepth;
    for (size_t o = 0; o < objects.size(); ++o) {
      const Object& ob = objects[o];
      auto it = byDepth.find(ob.depth);
      if (it == byDepth.end())
        it = byDepth.emplace(ob.depth, cgh::reconstructIntensity(h, ob.depth, whole, propagate))
                 .first;
      const std::vector<double>& full = it->second;
      size_t n = 0;
      for (int y = ob.y0; y < ob.y1; ++y)
        for (int x = ob.x0; x < ob.x1; ++x)
          images[o][n++] +=
              full[size_t(y) * size_t(h.width) + size_t(x)] / double(holograms.size());
    }
  }
  return images;
}

// sqrt(Σ (a − r)²) / sqrt(Σ r²); NaN when the reference is dark.
double imageError(const std::vector<double>& a, const std::vector<double>& r) {
  double diff = 0, norm = 0;
  for (size_t k = 0; k < a.size() && k < r.size(); ++k) {
    diff += (a[k] - r[k]) * (a[k] - r[k]);
    norm += r[k] * r[k];
  }
  return norm > 0 ? std::sqrt(diff / norm) : kNaN;
}

// The same with each image divided by its mean first: the error of the image's structure
// (speckle, edges, occlusion), blind to its overall brightness.
double shapeError(const std::vector<double>& a, const std::vector<double>& r) {
  double ma = 0, mr = 0;
  for (size_t k = 0; k < a.size() && k < r.size(); ++k) {
    ma += a[k];
    mr += r[k];
  }
  if (!(ma > 0) || !(mr > 0)) return kNaN;
  double diff = 0, norm = 0;
  for (size_t k = 0; k < a.size() && k < r.size(); ++k) {
    const double x = a[k] / ma, y = r[k] / mr;
    diff += (x - y) * (x - y);
    norm += y * y;
  }
  return std::sqrt(diff / norm);
}

std::vector<double> imageErrors(const ObjectImages& a, const ObjectImages& r, bool shape = false) {
  std::vector<double> e;
  for (size_t o = 0; o < a.size() && o < r.size(); ++o)
    e.push_back(shape ? shapeError(a[o], r[o]) : imageError(a[o], r[o]));
  return e;
}

// The image quality of each object (cgh/image_quality.h): the K holograms reconstructed
// through the quality pupil at the object's depth, their intensities averaged (speckle), against
// the true image, inside the object's image grown by the comparison's blur.
struct Truth {
  cgh::Pupil pupil;
  std::vector<std::vector<double>> images;  // per object, whole plane
};

// The detail an image is rated at: a fixed length (> 0), else qualityBlur of `of` (the sweep's
// coarsest density, so that every density is rated at one scale) or of the density itself.
struct RatingDetail {
  double fixed = 0;
  std::optional<cgh::HologramSettings> of;
  double at(const cgh::HologramSettings& s, double depth, double pupilRadius) const {
    return fixed > 0 ? fixed : cgh::qualityBlur(of ? *of : s, depth, pupilRadius);
  }
};

void rateImages(const std::vector<cgh::ComplexField>& holograms,
                const std::vector<Object>& objects, const Truth& truth,
                const cgh::HologramSettings& s, const RatingDetail& detail,
                const cgh::Propagator& propagate, std::vector<double>& correlation,
                std::vector<double>& error) {
  correlation.assign(objects.size(), kNaN);
  error.assign(objects.size(), kNaN);
  std::map<double, std::vector<double>> byDepth;  // objects at one depth share it
  for (size_t o = 0; o < objects.size(); ++o) {
    const Object& ob = objects[o];
    auto it = byDepth.find(ob.depth);
    if (it == byDepth.end()) {
      std::vector<double> mean(size_t(s.width) * size_t(s.height), 0.0);
      for (const cgh::ComplexField& h : holograms) {
        const std::vector<double> one = cgh::reconstructIntensity(h, ob.depth, truth.pupil, propagate);
        for (size_t k = 0; k < one.size(); ++k) mean[k] += one[k] / double(holograms.size());
      }
      it = byDepth.emplace(ob.depth, std::move(mean)).first;
    }
    const double blur = detail.at(s, ob.depth, truth.pupil.radius);
    const int grow = int(std::ceil(blur / s.pitch));
    const cgh::PixelRegion region{ob.x0 - grow, ob.y0 - grow, ob.x1 + grow, ob.y1 + grow};
    const cgh::ImageQuality q = cgh::compareImages(it->second, truth.images[o], s.width,
                                                           s.height, s.pitch, blur, region);
    correlation[o] = q.correlation;
    error[o] = q.error;
  }
}

// ‖H − R‖ / ‖R‖ pooled over the seeds: sqrt(Σ_k ‖H_k − R_k‖² / Σ_k ‖R_k‖²).
template <class F>
double pooledFieldError(size_t seeds, const F& diffAndNorm) {
  double diff = 0, norm = 0;
  for (size_t k = 0; k < seeds; ++k) diffAndNorm(k, diff, norm);
  if (norm > 0) return std::sqrt(diff / norm);
  return diff > 0 ? std::numeric_limits<double>::infinity() : 0.0;
}

double relativeError(const Field32& a, const Field32& r) {
  return pooledFieldError(1, [&](size_t, double& diff, double& norm) {
    for (size_t i = 0; i < a.size() && i < r.size(); ++i) {
      const std::complex<double> x(a[i]), y(r[i]);
      diff += std::norm(x - y);
      norm += std::norm(y);
    }
  });
}

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string errorText(double e) {
  if (std::isnan(e)) return "-";
  if (e == 0) return "0";
  return fmt("%.2e", e);
}

std::string secondsText(double s) {
  if (!std::isfinite(s)) return "-";
  if (s >= 100) return fmt("%.0f s", s);
  if (s >= 1e-3) return fmt("%.3g s", s);
  return fmt("%.3g ms", s * 1e3);
}

std::string angleText(double radians) {
  return fmt("%.4g deg", radians * 180.0 / 3.14159265358979323846);
}

std::string csvNumber(double v) { return std::isfinite(v) ? fmt("%.9g", v) : std::string(); }

std::string csvName(const std::string& name) {
  std::string out;
  for (char c : name)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return out;
}

std::string padLeft(const std::string& s, size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

std::string clipName(const std::string& s, size_t width) {
  return s.size() <= width ? s : s.substr(0, width - 1) + "~";
}

// The options report refuses (it sweeps its own strides, offsets and models), and the models
// of --sources, in order, once each.
std::vector<cgh::SourceModel> checkedModels(const ReportOptions& o) {
  if (!o.render.quality.empty())
    throwUsage("--quality: report sweeps its own strides; give --strides");
  if (o.render.stride != -1) throwUsage("--stride: report sweeps its own strides; give --strides");
  if (o.render.offset != "0,0")
    throwUsage("--offset: report casts offset 0,0 and, for the progressive curve, every offset");
  if (o.out.empty()) throwUsage("--out: must not be empty");
  if (o.strides.empty()) throwUsage("--strides: give at least one stride");
  if (o.sources.empty()) throwUsage("--sources: give at least one of hit, cell");
  if (o.render.source != "auto") throwUsage("--source: report sweeps its own models; give --sources");
  std::vector<cgh::SourceModel> models;
  for (const std::string& m : o.sources) {
    const cgh::SourceModel model = m == "cell" ? cgh::SourceModel::Cell : cgh::SourceModel::Hit;
    if (std::find(models.begin(), models.end(), model) == models.end()) models.push_back(model);
  }
  for (int s : o.strides)
    if (s < 1) throwUsage("--strides: " + std::to_string(s) + " is not a stride (at least 1)");

  return models;
}

// Every density of the sweep, coarse to fine: each stride of --strides at --theta-step and
// stride 1 at each --theta-steps, for each model (the reference and stride 1 at --theta-step
// for the hit model always). refIndex: the full fan at the finest step (the reference);
// fullIndex: the full fan at --theta-step.
std::vector<Density> sweepDensities(const ReportOptions& o, const cgh::HologramSettings& bs,
                                    const std::vector<cgh::SourceModel>& models, size_t& refIndex,
                                    size_t& fullIndex) {
  std::vector<Density> densities;
  auto addOne = [&](int stride, double thetaStep, cgh::SourceModel source) {
    for (const Density& d : densities)
      if (d.stride == stride && d.source == source &&
          std::fabs(d.thetaStep - thetaStep) <= 1e-12 * thetaStep)
        return;
    cgh::HologramSettings s = bs;
    s.stride = stride;
    s.thetaStep = thetaStep;
    Density d;
    d.stride = stride;
    d.thetaStep = thetaStep;
    d.source = source;
    d.fanN = cgh::makeFan(s).n;
    d.raysPerAxis = raysPerAxis(d.fanN, stride);
    densities.push_back(d);
  };
  auto addDensity = [&](int stride, double thetaStep) {
    // The reference and stride 1 at --theta-step are the hit model's, whatever --sources says.
    if (stride == 1 || std::find(models.begin(), models.end(), cgh::SourceModel::Hit) != models.end())
      addOne(stride, thetaStep, cgh::SourceModel::Hit);
    if (std::find(models.begin(), models.end(), cgh::SourceModel::Cell) != models.end())
      addOne(stride, thetaStep, cgh::SourceModel::Cell);
  };
  for (int s : o.strides) addDensity(s, bs.thetaStep);
  addDensity(1, bs.thetaStep);
  double finest = bs.thetaStep;
  for (const std::string& text : o.thetaSteps) {
    const double step = cgh::parseAngle(text, "--theta-steps");
    if (!(step > 0)) throwUsage("--theta-steps: '" + text + "' must be a positive angle");
    addDensity(1, step);
    finest = std::min(finest, step);
  }
  std::sort(densities.begin(), densities.end(), [](const Density& a, const Density& b) {
    if (a.raysPerAxis != b.raysPerAxis) return a.raysPerAxis < b.raysPerAxis;
    if (a.stride != b.stride) return a.stride > b.stride;
    return a.source < b.source;
  });
  for (size_t k = 0; k < densities.size(); ++k) {
    Density& d = densities[k];
    if (d.source != cgh::SourceModel::Hit) continue;
    if (d.stride == 1 && std::fabs(d.thetaStep - finest) <= 1e-12 * finest) {
      d.reference = true;
      refIndex = k;
    }
    if (d.stride == 1 && std::fabs(d.thetaStep - bs.thetaStep) <= 1e-12 * bs.thetaStep) {
      d.full = true;
      fullIndex = k;
    }
  }
  return densities;
}

// Rays with independent random phases (a phase cell finer than the rays' spacing on the
// surfaces) make a stride-s frame an unbiased but noisy estimate: ‖H_s − H‖/‖H‖ ≈ sqrt(s² − 1)
// whatever the fan, and its intensity about s² too bright. True when every strided density of
// the hit model shows it (within 25%); `ratios` gets each one's ‖H_s − H‖/‖H‖ / sqrt(s² − 1).
bool stridedFramesAreNoise(const std::vector<Density>& densities, nlohmann::json& ratios) {
  int count = 0, matching = 0;
  for (const Density& d : densities)
    if (d.stride > 1 && d.source == cgh::SourceModel::Hit && std::isfinite(d.fieldError)) {
      const double ratio = d.fieldError / std::sqrt(double(d.stride) * d.stride - 1.0);
      ratios.push_back({{"stride", d.stride}, {"theta_step_rad", d.thetaStep}, {"ratio", ratio}});
      ++count;
      matching += ratio > 0.75 && ratio < 1.25;
    }
  return count > 0 && matching == count;
}

// What to pick, for the JSON and for the table's lines.
struct Picks {
  nlohmann::json picks = nlohmann::json::array();
  std::vector<std::string> pickLines;
};

// What a finished sweep hands to its outputs (the table, the CSV, the chart, the JSON).
struct Sweep {
  const ReportOptions& o;
  const cgh::HologramSettings& bs;
  const cgh::Fan& baseFan;
  const std::vector<Density>& densities;
  size_t refIndex;
  const std::vector<Object>& objects;
  const std::vector<ProgressivePoint>& curve;
  int S;  // the progressive curve's stride (0: none)
  cgh::SourceModel progressiveModel;
  const std::vector<cgh::SourceModel>& models;
  size_t K, R;
  bool numerical, reduced;
  std::string deviceName, backend, propagationDevice, detailText, reducedNote;
  const Truth& truth;
  const std::vector<std::string>& notes;

  // PREFIX.json: the sweep, its densities, the progressive curve and the picks.
  nlohmann::json toJson(const nlohmann::json& picks, bool noiseDominated,
                        const nlohmann::json& noiseRatios, const nlohmann::json& files) const;
  std::string csvText() const;          // PREFIX.csv: a row per density and progressive point
  std::vector<uint8_t> chartPng() const;  // PREFIX.png: error against time per frame
  // The table on stdout, with the picks and the notes.
  void printTable(const Picks& chosen, bool noiseDominated, const std::string& noiseNote,
                  const std::string& jsonPath, const std::string& csvPath,
                  const std::string& pngPath) const;
};

// PREFIX.json: the sweep, its densities, the progressive curve and the picks.
nlohmann::json Sweep::toJson(const nlohmann::json& picks, bool noiseDominated,
                             const nlohmann::json& noiseRatios, const nlohmann::json& files) const {
  // CSV.
  // JSON.
  nlohmann::json jobjects = nlohmann::json::array();
  for (const Object& ob : objects)
    jobjects.push_back(
        {{"id", ob.id},
         {"name", ob.name},
         {"triangles", ob.triangles},
         {"depth_m", ob.depth},
         {"bounds_min_m", {ob.bounds.min.x, ob.bounds.min.y, ob.bounds.min.z}},
         {"bounds_max_m", {ob.bounds.max.x, ob.bounds.max.y, ob.bounds.max.z}},
         {"image_pixels", {{"x0", ob.x0}, {"y0", ob.y0}, {"x1", ob.x1}, {"y1", ob.y1}}}});
  nlohmann::json jdens = nlohmann::json::array();
  for (const Density& d : densities)
    jdens.push_back({{"stride", d.stride},
                     {"source", sourceName(d.source)},
                     {"phase_cell_m", d.phaseCell},
                     {"image_correlation", number(d.qualityMean)},
                     {"image_correlation_per_object", numbers(d.quality)},
                     {"image_error", number(d.qualityErrorMean)},
                     {"image_error_per_object", numbers(d.qualityError)},
                     {"theta_step_rad", d.thetaStep},
                     {"fan_n", d.fanN},
                     {"rays_per_axis", d.raysPerAxis},
                     {"reference", d.reference},
                     {"rays_cast", d.raysCast},
                     {"rays_hit", d.raysHit},
                     {"seconds_per_frame", d.medianSeconds},
                     {"seconds_all", d.seconds},
                     {"reconstruction_error", number(d.reconMean)},
                     {"reconstruction_error_per_object", numbers(d.recon)},
                     {"reconstruction_shape_error", number(d.shapeMean)},
                     {"reconstruction_shape_error_per_object", numbers(d.shape)},
                     {"field_error", number(d.fieldError)},
                     {"numerical_error", number(d.numericalError)},
                     {"cpu_reference_seconds", number(d.cpuSeconds)}});
  nlohmann::json jprog = nullptr;
  if (S > 0) {
    nlohmann::json points = nlohmann::json::array();
    for (const ProgressivePoint& p : curve)
      points.push_back({{"k", p.k},
                        {"offset", {p.a, p.b}},
                        {"seconds", p.seconds},
                        {"elapsed_s", p.elapsed},
                        {"field_error", number(p.fieldError)},
                        {"reconstruction_error", number(p.reconMean)},
                        {"reconstruction_error_per_object",
                         p.recon.empty() ? nlohmann::json(nullptr) : numbers(p.recon)},
                        {"reconstruction_shape_error", number(p.shapeMean)},
                        {"image_correlation", number(p.qualityMean)},
                        {"reconstruction_shape_error_per_object",
                         p.shape.empty() ? nlohmann::json(nullptr) : numbers(p.shape)}});
    jprog = {{"stride", S},
             {"source", sourceName(progressiveModel)},
             {"theta_step_rad", bs.thetaStep},
             {"sub_frames", S * S},
             {"order", "row-major: k - 1 = a * stride + b, offset (a, b)"},
             {"field_error_against", {{"stride", 1}, {"theta_step_rad", bs.thetaStep}}},
             {"final_field_error",
              curve.empty() ? nlohmann::json(nullptr) : number(curve.back().fieldError)},
             {"points", points}};
  }
  nlohmann::json jseeds = nlohmann::json::array();
  for (size_t k = 0; k < K; ++k) jseeds.push_back(bs.seed + unsigned(k));
  return {
      {"scene", o.scene},
      {"device", deviceName},
      {"backend", backend},
      {"reconstruction", propagationDevice},
      {"width", bs.width},
      {"height", bs.height},
      {"pitch_m", bs.pitch},
      {"wavelength_m", bs.wavelength},
      {"theta_max_rad", baseFan.thetaMax},
      {"theta_step_rad", bs.thetaStep},
      {"phase_field", bs.phaseField == cgh::PhaseField::Zero ? "zero" : "lattice"},
      {"seeds", jseeds},
      {"average", K},
      {"repeat", R},
      {"reduced", reduced},
      {"note", reducedNote},
      {"reference", {{"stride", 1}, {"theta_step_rad", densities[refIndex].thetaStep}}},
      {"quality_pupil", {{"x_m", truth.pupil.x}, {"y_m", truth.pupil.y}, {"radius_m", truth.pupil.radius}}},
      {"rating_detail", {{"mode", o.detail == "common" || o.detail == "density" ? o.detail : "length"},
                         {"text", detailText}}},
      {"metrics",
       {{"seconds_per_frame", "median of the hologram computation's seconds over seeds x repeats"},
        {"image_correlation",
         "per object: Pearson correlation of the seed-averaged reconstruction through the quality "
         "pupil at the object's depth with the scene's true image seen from the pupil, both "
         "blurred to the rating detail (rating_detail: by default the sweep's coarsest density's, "
         "max of depth*stride*theta_step, the pupil's diffraction limit, 2 pitches), inside the "
         "object's image; the mean over objects"},
        {"image_error", "||a*R - T|| / ||T|| over the same pixels, a the least-squares scale"},
        {"reconstruction_error",
         "per object: sqrt(sum (I - I_ref)^2 / sum I_ref^2) over the object's image, I the "
         "seed-averaged intensity reconstructed at the object's depth; the mean over objects"},
        {"reconstruction_shape_error",
         "the same with each image divided by its mean over the object's image first (structure, "
         "blind to overall brightness)"},
        {"field_error", "||H - H_ref|| / ||H_ref||, pooled over the seeds"},
        {"numerical_error",
         "||H_backend - H_cpu|| / ||H_cpu|| (vulkan or fast-cpu against the double reference) at the same density, first seed; null with --backend "
         "cpu or --no-numerical"}}},
      {"objects", jobjects},
      {"notes", notes},
      {"densities", jdens},
      {"progressive", jprog},
      {"recommendation", picks},
      {"noise_dominated", noiseDominated},
      {"field_error_over_sqrt_s2_minus_1", noiseRatios},
      {"files", files}};
}


Picks pickDensities(const std::vector<Density>& densities) {
  Picks out;
  nlohmann::json& picks = out.picks;
  std::vector<std::string>& pickLines = out.pickLines;
  // What to pick: the fastest density and model whose image reaches each correlation with the
  // true image (the main axis), then the fastest under each reconstruction-error budget.
  for (double target : {0.8, 0.9, 0.95}) {
    const Density* best = nullptr;
    for (const Density& d : densities)
      if (std::isfinite(d.qualityMean) && d.qualityMean >= target &&
          (!best || d.medianSeconds < best->medianSeconds))
        best = &d;
    if (!best) {
      pickLines.push_back("image correlation >= " + fmt("%.2f", target) + ": none of the sweep");
      continue;
    }
    picks.push_back({{"min_image_correlation", target},
                     {"stride", best->stride},
                     {"source", sourceName(best->source)},
                     {"theta_step_rad", best->thetaStep},
                     {"seconds_per_frame", best->medianSeconds},
                     {"image_correlation", number(best->qualityMean)}});
    pickLines.push_back("image correlation >= " + fmt("%.2f", target) + ": stride " +
                        std::to_string(best->stride) + ", --source " + sourceName(best->source) +
                        " at " + angleText(best->thetaStep) + ", " +
                        secondsText(best->medianSeconds) + " per frame (" +
                        fmt("%.3f", best->qualityMean) + ")");
  }
  const double budgets[] = {0.3, 0.1, 0.03};
  {
    // Budgets that pick the same density share one line.
    const Density* previous = nullptr;
    std::string budgetsText;
    auto flush = [&] {
      if (!previous) return;
      pickLines.push_back("reconstruction error <= " + budgetsText + ": stride " +
                          std::to_string(previous->stride) + ", --source " +
                          sourceName(previous->source) + " at " +
                          angleText(previous->thetaStep) +
                          (previous->reference ? " (full quality)" : "") + ", " +
                          secondsText(previous->medianSeconds) + " per frame");
    };
    for (double budget : budgets) {
      const Density* best = nullptr;
      for (const Density& d : densities)
        if (std::isfinite(d.reconMean) && d.reconMean <= budget &&
            (!best || d.medianSeconds < best->medianSeconds))
          best = &d;
      if (!best) continue;
      picks.push_back({{"max_reconstruction_error", budget},
                       {"stride", best->stride},
                       {"source", sourceName(best->source)},
                       {"theta_step_rad", best->thetaStep},
                       {"seconds_per_frame", best->medianSeconds},
                       {"reconstruction_error", number(best->reconMean)}});
      const std::string text = fmt("%.0f", budget * 100) + "%";
      if (best == previous) {
        budgetsText += ", " + text;
      } else {
        flush();
        previous = best;
        budgetsText = text;
      }
    }
    flush();
  }
  return out;
}

std::string Sweep::csvText() const {
  // CSV.
  std::ostringstream csv;
  csv << "kind,stride,theta_step_rad,rays_per_axis,rays_cast,k,offset_a,offset_b,seconds_per_frame,"
         "elapsed_s,reconstruction_error,reconstruction_shape_error,field_error,numerical_error,"
         "source,image_correlation,image_error";
  for (const Object& ob : objects) csv << ",reconstruction_error_" << csvName(ob.name);
  csv << "\n";
  for (const Density& d : densities) {
    csv << (d.reference ? "reference" : "density") << ',' << d.stride << ','
        << csvNumber(d.thetaStep) << ',' << d.raysPerAxis << ',' << d.raysCast << ",,,,"
        << csvNumber(d.medianSeconds) << ",," << csvNumber(d.reconMean) << ','
        << csvNumber(d.shapeMean) << ',' << csvNumber(d.fieldError) << ','
        << csvNumber(d.numericalError) << ',' << sourceName(d.source) << ','
        << csvNumber(d.qualityMean) << ',' << csvNumber(d.qualityErrorMean);
    for (size_t ob = 0; ob < objects.size(); ++ob)
      csv << ',' << (ob < d.recon.size() ? csvNumber(d.recon[ob]) : std::string());
    csv << "\n";
  }
  for (const ProgressivePoint& p : curve) {
    csv << "progressive," << S << ',' << csvNumber(bs.thetaStep) << ',' << raysPerAxis(baseFan.n, S)
        << ",," << p.k << ',' << p.a << ',' << p.b << ',' << csvNumber(p.seconds) << ','
        << csvNumber(p.elapsed) << ',' << csvNumber(p.reconMean) << ',' << csvNumber(p.shapeMean)
        << ',' << csvNumber(p.fieldError) << ",," << sourceName(progressiveModel) << ','
        << csvNumber(p.qualityMean) << ',';
    for (size_t ob = 0; ob < objects.size(); ++ob)
      csv << ',' << (ob < p.recon.size() ? csvNumber(p.recon[ob]) : std::string());
    csv << "\n";
  }

  return csv.str();
}

std::vector<uint8_t> Sweep::chartPng() const {
  // PNG: error against time per frame.
  cgh::LogLogChart chart;
  chart.title = "holocast report: " + std::filesystem::path(o.scene).filename().string() + ", " +
                std::to_string(bs.width) + "x" + std::to_string(bs.height) + ", " + deviceName;
  chart.xLabel = "time per frame (s); progressive: elapsed time (s)";
  chart.yLabel = "relative error";
  {
    // Densities in order of time, so the polylines run left to right.
    std::vector<const Density*> byTime;
    for (const Density& d : densities) byTime.push_back(&d);
    std::stable_sort(byTime.begin(), byTime.end(), [](const Density* a, const Density* b) {
      return a->medianSeconds < b->medianSeconds;
    });
    cgh::PlotSeries recon{"reconstruction", {}, {}, {200, 40, 40}, cgh::Marker::Circle};
    cgh::PlotSeries shape{
        "reconstruction, shape", {}, {}, {240, 110, 150}, cgh::Marker::Circle};
    cgh::PlotSeries field{"field", {}, {}, {30, 90, 200}, cgh::Marker::Square};
    cgh::PlotSeries numericalSeries{
        "numerical (vs CPU)", {}, {}, {30, 150, 60}, cgh::Marker::Triangle};
    for (const Density* d : byTime) {
      if (d->source != cgh::SourceModel::Hit) continue;  // the errors: the hit model's
      recon.x.push_back(d->medianSeconds);
      recon.y.push_back(d->reconMean);
      shape.x.push_back(d->medianSeconds);
      shape.y.push_back(d->shapeMean);
      field.x.push_back(d->medianSeconds);
      field.y.push_back(d->fieldError);
      numericalSeries.x.push_back(d->medianSeconds);
      numericalSeries.y.push_back(d->numericalError);
    }
    // The main axis: 1 − image correlation, one polyline per model.
    for (cgh::SourceModel model : models) {
      cgh::PlotSeries q{std::string("image: 1 - correlation, --source ") + sourceName(model),
                            {}, {},
                            model == cgh::SourceModel::Cell ? cgh::Rgb{0, 0, 0}
                                                                : cgh::Rgb{120, 120, 120},
                            cgh::Marker::Diamond};
      for (const Density* d : byTime)
        if (d->source == model) {
          q.x.push_back(d->medianSeconds);
          q.y.push_back(1.0 - d->qualityMean);
        }
      chart.series.push_back(q);
    }
    chart.series.push_back(recon);
    chart.series.push_back(shape);
    chart.series.push_back(field);
    if (numerical) chart.series.push_back(numericalSeries);
    if (S > 0) {
      cgh::PlotSeries pf{
          "progressive " + std::to_string(S) + "x" + std::to_string(S) + ": field",
          {},
          {},
          {150, 60, 180},
          cgh::Marker::Diamond};
      cgh::PlotSeries pr{
          "progressive " + std::to_string(S) + "x" + std::to_string(S) + ": reconstruction",
          {},
          {},
          {230, 140, 20},
          cgh::Marker::Cross};
      pf.dash = 4;
      pr.dash = 4;
      for (const ProgressivePoint& p : curve) {
        pf.x.push_back(p.elapsed);
        pf.y.push_back(p.fieldError);
        if (!p.recon.empty()) {
          pr.x.push_back(p.elapsed);
          pr.y.push_back(p.reconMean);
        }
      }
      chart.series.push_back(pf);
      chart.series.push_back(pr);
    }
    chart.notes.push_back("reference: stride 1 at " + angleText(densities[refIndex].thetaStep) +
                          " (error 0, not drawn); mean of objects, K = " + std::to_string(K) +
                          " seeds");
    if (reduced)
      chart.notes.push_back("reduced sweep: " + std::to_string(bs.width) + "x" +
                            std::to_string(bs.height) + " at " + angleText(bs.thetaStep) +
                            " (HEO 1080P: 1920x1080; paper: 0.01 deg)");
  }
  const cgh::Canvas canvas = cgh::renderLogLogChart(chart);
  const std::vector<uint8_t> png = cgh::rgbPng(canvas);

  return png;
}

void Sweep::printTable(const Picks& chosen, bool noiseDominated, const std::string& noiseNote,
                       const std::string& jsonPath, const std::string& csvPath,
                       const std::string& pngPath) const {
  const std::vector<std::string>& pickLines = chosen.pickLines;
  // The table.
  std::printf("holocast report: %s on %s (%s); reconstruction on %s\n", o.scene.c_str(),
              deviceName.c_str(), backend.c_str(), propagationDevice.c_str());
  std::printf(
      "hologram: %dx%d samples, pitch %s, wavelength %s, theta_max %s, base theta step %s\n",
      bs.width, bs.height, cgh::formatLength(bs.pitch).c_str(),
      cgh::formatLength(bs.wavelength).c_str(), angleText(baseFan.thetaMax).c_str(),
      angleText(bs.thetaStep).c_str());
  if (reduced) std::printf("note: %s\n", reducedNote.c_str());
  std::printf(
      "reference: stride 1 at %s; speckle: K = %zu seeds (%u..%u); time: median of %zu render(s) "
      "per density (hologram computation only)\n",
      angleText(densities[refIndex].thetaStep).c_str(), K, bs.seed, bs.seed + unsigned(K) - 1,
      K * R);
  for (const Object& ob : objects)
    std::printf("object %s: depth %s, %zu triangles, image pixels x %d..%d, y %d..%d\n",
                ob.name.c_str(), cgh::formatLength(ob.depth).c_str(), ob.triangles, ob.x0,
                ob.x1 - 1, ob.y0, ob.y1 - 1);
  for (const std::string& n : notes) std::printf("note: %s\n", n.c_str());
  const bool perObject = objects.size() > 1 && objects.size() <= 4;
  std::printf("image quality: through a pupil of radius %s at the centre, against the true image, "
              "%s (correlation 1 = as sharp as that detail allows)\n",
              cgh::formatLength(truth.pupil.radius).c_str(), detailText.c_str());
  std::string header =
      " stride  source  theta step  rays/axis  rays cast     s/frame  image corr   image err   recon err   shape err";
  if (perObject)
    for (const Object& ob : objects) header += "  " + padLeft(clipName(ob.name, 14), 14);
  header += "   field err   numerical";
  std::printf("\n%s\n", header.c_str());
  for (const Density& d : densities) {
    std::string line = padLeft(std::to_string(d.stride), 7) + padLeft(sourceName(d.source), 8) +
                       padLeft(angleText(d.thetaStep), 12) +
                       padLeft(std::to_string(d.raysPerAxis), 11) +
                       padLeft(cgh::formatCount(double(d.raysCast)), 11) +
                       padLeft(secondsText(d.medianSeconds), 12) +
                       padLeft(std::isfinite(d.qualityMean) ? fmt("%.3f", d.qualityMean) : "-", 12) +
                       padLeft(std::isfinite(d.qualityErrorMean) ? fmt("%.3f", d.qualityErrorMean) : "-", 12) +
                       padLeft(errorText(d.reconMean), 12) + padLeft(errorText(d.shapeMean), 12);
    if (perObject)
      for (size_t ob = 0; ob < objects.size(); ++ob)
        line += "  " + padLeft(ob < d.recon.size() ? errorText(d.recon[ob]) : "-", 14);
    line += padLeft(errorText(d.fieldError), 12) + padLeft(errorText(d.numericalError), 12);
    if (d.reference) line += "  (reference)";
    std::printf("%s\n", line.c_str());
  }
  if (S > 0 && !curve.empty()) {
    std::printf(
        "\nprogressive accumulation at stride %d, --source %s (%d sub-frames, offsets in row-major "
        "order; field error against stride 1 at %s; every k in %s):\n",
        S, sourceName(progressiveModel), S * S, angleText(bs.thetaStep).c_str(), csvPath.c_str());
    std::printf("      k  offset     s/frame     elapsed  image corr   field err   recon err   shape err\n");
    for (const ProgressivePoint& p : curve) {
      if (p.recon.empty() && p.k != int(curve.size())) continue;
      std::printf("%7d  %-6s%12s%12s%12s%12s%12s%12s\n", p.k,
                  (std::to_string(p.a) + "," + std::to_string(p.b)).c_str(),
                  secondsText(p.seconds).c_str(), secondsText(p.elapsed).c_str(),
                  std::isfinite(p.qualityMean) ? fmt("%.3f", p.qualityMean).c_str() : "-",
                  errorText(p.fieldError).c_str(), errorText(p.reconMean).c_str(),
                  errorText(p.shapeMean).c_str());
    }
  }
  std::printf("\npick (the fastest density and model reaching each image correlation, then within "
              "each budget of mean reconstruction error against the reference):\n");
  for (const std::string& line : pickLines) std::printf("  %s\n", line.c_str());
  if (S > 1 && !curve.empty())
    std::printf(
        "  or accumulate stride %d progressively: full quality after %d frames (%s in all), "
        "field error %s\n",
        S, S * S, secondsText(curve.back().elapsed).c_str(),
        errorText(curve.back().fieldError).c_str());
  if (noiseDominated) std::printf("note: %s\n", noiseNote.c_str());
  std::printf("wrote %s, %s, %s\n", jsonPath.c_str(), csvPath.c_str(), pngPath.c_str());
}

}  // namespace

CLI::App* addReportCommand(CLI::App& app, ReportOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Error against run time over a sweep of angular densities (strides, theta steps), to pick a "
      "quality: a table, PREFIX.json, PREFIX.csv and PREFIX.png (log-log chart)");
  cmd->add_option("scene", o.scene, "Scene file (.gltf or .glb)")->required();
  addHologramOptions(cmd, o.render);
  cmd->get_option("--size")->description(
      "Hologram samples, WxH (default 128x96, a reduced size for a quick sweep; 1920x1080 is the "
      "HEO 1080P)");
  cmd->get_option("--theta-step")
      ->description(
          "Angular step of the strided sweep, an angle (default 0.05deg; the paper's is 0.01deg)");
  // The sweep sets these; they are refused (see runReportCommand) and hidden from the help.
  cmd->get_option("--quality")->group("");
  cmd->get_option("--stride")->group("");
  cmd->get_option("--offset")->group("");
  cmd->get_option("--source")->group("");
  cmd->add_option("--strides", o.strides,
                  "Strides to sweep at --theta-step, from preview to full (default 10,5,3,2,1; "
                  "stride 1 is always measured)")
      ->delimiter(',')
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--sources", o.sources,
                  "Point-source models to sweep, each at every density (default hit,cell; SPEC 5b)")
      ->delimiter(',')
      ->check(CLI::IsMember({"hit", "cell"}));
  cmd->add_option("--theta-steps", o.thetaSteps,
                  "Angular steps to sweep at stride 1 as well, angles (e.g. 0.1deg,0.02deg); the "
                  "finest step of the sweep is the full-quality reference")
      ->delimiter(',');
  cmd->add_option("--detail", o.detail,
                  "Detail the image quality is rated at: common (default: one for the whole sweep, "
                  "the coarsest density's, so that densities compare at one scale), density (each "
                  "density's finest), or a length");
  cmd->add_option("--average", o.average,
                  "Seeds K (seed .. seed+K-1) whose reconstructed intensities are averaged "
                  "against speckle (default 2)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--repeat", o.repeat,
                  "Renders R per seed and density to time; the median is reported (default 1)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--progressive", o.progressive,
                  "Stride S of the progressive-accumulation curve, S^2 sub-frames (default: the "
                  "coarsest stride <= 5 of the sweep; 0: none)")
      ->check(CLI::Range(0, 50));
  cmd->add_option("--progressive-source", o.progressiveSource,
                  "Model of the progressive curve: hit (converges to full quality, default) | cell "
                  "(converges to the full fan with stride S's cells; no field error)")
      ->check(CLI::IsMember({"hit", "cell"}));
  cmd->add_option("--out", o.out,
                  "Output prefix: PREFIX.json, PREFIX.csv, PREFIX.png (default: report)");
  cmd->add_flag(
      "--no-numerical", o.noNumerical,
      "Skip the CPU double-precision reference renders (the numerical error; on a GPU they "
      "dominate the run time of a large sweep)");
  cmd->add_flag("--json", o.json, "Print the JSON on stdout instead of the table");
  return cmd;
}

int runReportCommand(const ReportOptions& o) {
  const std::vector<cgh::SourceModel> models = checkedModels(o);
  RenderRequest base = makeRequest(o.render, o.scene);
  base.progress = false;
  // The report times the backend a render would take (auto: Vulkan on a GPU, else fast-cpu)
  // and compares its field with the double reference's.
  base.backend = resolveBackend(base.backend, base.device);
  base.settings.source = cgh::SourceModel::Hit;  // the reference's and the progressive curve's
  const cgh::HologramSettings& bs = base.settings;
  const bool cpuBackend = base.backend == Backend::Cpu;
  const bool vulkanBackend = base.backend == Backend::Vulkan;
  const bool numerical = !cpuBackend && !o.noNumerical;

  // The densities, validated before anything is rendered.
  size_t refIndex = 0, fullIndex = 0;
  std::vector<Density> densities = sweepDensities(o, bs, models, refIndex, fullIndex);
  int progressiveStride = o.progressive;
  if (progressiveStride < 0) {
    progressiveStride = 1;
    for (int s : o.strides)
      if (s <= 5) progressiveStride = std::max(progressiveStride, s);
  }
  const cgh::Fan baseFan = cgh::makeFan(bs);

  std::filesystem::path prefix(o.out);
  if (prefix.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(prefix.parent_path(), ec);
    if (ec)
      throw Error(ErrorKind::Input, "--out: cannot create directory '" +
                                        prefix.parent_path().string() + "': " + ec.message());
  }

  std::vector<std::string> notes;
  cgh::Aabb sceneBounds;
  const std::vector<Object> objects = sceneObjects(base, baseFan, sceneBounds, notes);
  if (objects.empty())
    throwInput(o.scene + ": no object in front of the hologram window to reconstruct" +
               (notes.empty() ? std::string() : " (" + notes.front() + ")"));

  // The true images the quality measure compares with: the scene as runRender places it, seen
  // from the quality pupil, at each object's depth.
  Truth truth;
  truth.pupil = cgh::qualityPupil(bs);
  // One rating detail for the sweep by default: the coarsest density's (its hit spacing), so that
  // a finer density is not rated at a finer scale, where the speckle of K seeds dominates.
  RatingDetail ratingDetail;
  std::string detailText;
  if (o.detail == "common") {
    const Density* coarsest = &densities.front();
    for (const Density& d : densities)
      if (d.stride * d.thetaStep > coarsest->stride * coarsest->thetaStep) coarsest = &d;
    cgh::HologramSettings s = bs;
    s.stride = coarsest->stride;
    s.thetaStep = coarsest->thetaStep;
    ratingDetail.of = s;
    detailText = "at one detail for the sweep, stride " + std::to_string(coarsest->stride) + "'s at " +
                 cgh::formatAngle(coarsest->thetaStep);
  } else if (o.detail == "density") {
    detailText = "each density at its finest detail";
  } else {
    ratingDetail.fixed = cgh::parseLength(o.detail, "--detail");
    if (!(ratingDetail.fixed > 0)) throwUsage("--detail: common, density or a positive length");
    detailText = "at " + cgh::formatLength(ratingDetail.fixed) + " detail";
  }
  {
    const cgh::SceneGeometry geometry = loadRenderGeometry(base);
    const cgh::Bvh bvh = cgh::buildBvh(geometry.position);
    for (const Object& ob : objects)
      truth.images.push_back(cgh::trueImage(geometry, bvh, bs, ob.depth, truth.pupil));
  }

  // The device for the reconstructions (and the estimate's rate).
  std::unique_ptr<gpu::VulkanContext> ctx;
  std::unique_ptr<gpu::PropagationPass> pass;
  cgh::Propagator propagate;
  std::string propagationDevice = "cpu (KISS FFT, float)";
  std::string deviceType = "cpu";
  if (vulkanBackend) {
    ctx = std::make_unique<gpu::VulkanContext>(base.device, validationRequested());
    deviceType = ctx->info().type;
  }
  if (ctx && ctx->info().float64) {
    pass = std::make_unique<gpu::PropagationPass>(*ctx, bs.width, bs.height);
    propagate = [&](const cgh::ComplexField& f, double z) { return pass->propagate(f, z); };
    propagationDevice = ctx->info().name + " (VkFFT, double)";
  } else {
    // The CPU's KISS FFT: for --backend cpu, and on a device without double (VkFFT is double).
    if (ctx) propagationDevice = "cpu (KISS FFT, float; " + ctx->info().name + " without shaderFloat64)";
    propagate = [](const cgh::ComplexField& f, double z) { return cgh::propagate(f, z); };
  }

  // The plan: every render in the order it runs, with an estimate of its seconds.
  const size_t K = size_t(o.average), R = size_t(o.repeat);
  std::map<std::pair<int, double>, double> rayCache;
  auto estimate = [&](bool cpu, int stride, double thetaStep) {
    cgh::HologramSettings s = bs;
    s.stride = stride;
    s.thetaStep = thetaStep;
    const cgh::Fan fan = cgh::makeFan(s);
    double rays;
    if (cpu) {
      rays = double(s.width) * s.height * std::pow(double(raysPerAxis(fan.n, stride)), 2);
    } else {
      auto key = std::make_pair(stride, thetaStep);
      auto it = rayCache.find(key);
      if (it == rayCache.end())
        it = rayCache
                 .emplace(key, sceneBounds.empty()
                                   ? 0.0
                                   : double(cgh::estimateRaysCast(sceneBounds, s, fan)))
                 .first;
      rays = it->second;
    }
    return 0.3 + rays / expectedRaysPerSecond(deviceType, cpu ? Backend::Cpu : base.backend);
  };
  SweepProgress progress(cgh::stderrIsTerminal());
  std::vector<size_t> order{refIndex};
  if (fullIndex != refIndex) order.push_back(fullIndex);
  for (size_t k = 0; k < densities.size(); ++k)
    if (k != refIndex && k != fullIndex) order.push_back(k);
  for (size_t k : order) {
    for (size_t n = 0; n < K * R; ++n)
      progress.plan(cpuBackend, estimate(cpuBackend, densities[k].stride, densities[k].thetaStep));
    if (numerical) progress.plan(true, estimate(true, densities[k].stride, densities[k].thetaStep));
  }
  const int S = progressiveStride;
  const cgh::SourceModel progressiveModel =
      o.progressiveSource == "cell" ? cgh::SourceModel::Cell : cgh::SourceModel::Hit;
  for (int n = 0; n < S * S * int(K); ++n)
    progress.plan(cpuBackend, estimate(cpuBackend, S, bs.thetaStep));
  const double plannedSeconds = progress.plannedSeconds();
  {
    const std::string device = ctx ? ctx->info().name : std::string(backendName(base.backend));
    const std::string line = "about " + cgh::formatDuration(plannedSeconds) + " for " +
                             std::to_string(progress.plannedRenders()) + " renders on " + device;
    if (plannedSeconds > base.refuseAboveSeconds && !base.force)
      throwUsage("this report would take " + line +
                 "; choose fewer or coarser --strides, a coarser --theta-step, a smaller --size or "
                 "--average, or add --force");
    if (cgh::stderrIsTerminal() && plannedSeconds > 10)
      std::fprintf(stderr, "holocast: report: estimated %s\n", line.c_str());
  }
  progress.start();

  std::string deviceName;
  auto request = [&](Backend backend, int stride, double thetaStep, int a, int b, size_t seed,
                     cgh::SourceModel source = cgh::SourceModel::Hit) {
    RenderRequest q = base;
    q.settings.source = source;
    q.backend = backend;
    q.settings.stride = stride;
    q.settings.thetaStep = thetaStep;
    q.settings.offsetA = a;
    q.settings.offsetB = b;
    q.settings.seed = bs.seed + unsigned(seed);
    q.quality = "stride " + std::to_string(stride);
    return q;
  };
  // Renders one density (K seeds × R repeats, and the CPU reference of the first seed).
  auto measure = [&](Density& d) {
    std::vector<Field32> fields(K);
    for (size_t k = 0; k < K; ++k)
      for (size_t r = 0; r < R; ++r) {
        RenderResult res = timedRender(
            request(base.backend, d.stride, d.thetaStep, 0, 0, k, d.source), progress);
        d.seconds.push_back(res.seconds);
        if (k == 0 && r == 0) {
          d.raysCast = res.raysCast;
          d.raysHit = res.raysHit;
          d.phaseCell = res.fan.phaseCell;
          deviceName = res.deviceName;
        }
        if (r == 0) fields[k] = std::move(res.field);
      }
    d.medianSeconds = median(d.seconds);
    if (numerical) {
      RenderResult cpu =
          timedRender(request(Backend::Cpu, d.stride, d.thetaStep, 0, 0, 0, d.source), progress);
      d.numericalError = relativeError(fields[0], cpu.field);
      d.cpuSeconds = cpu.seconds;
    }
    return fields;
  };
  auto imagesOf = [&](const std::vector<Field32>& fields) {
    std::vector<cgh::ComplexField> holograms;
    for (const Field32& f : fields) holograms.push_back(toField(f, bs));
    return averagedImages(holograms, objects, propagate);
  };
  auto rate = [&](const std::vector<cgh::ComplexField>& holograms, int stride, double thetaStep,
                  std::vector<double>& quality, std::vector<double>& error) {
    cgh::HologramSettings s = bs;
    s.stride = stride;
    s.thetaStep = thetaStep;
    rateImages(holograms, objects, truth, s, ratingDetail, propagate, quality, error);
  };
  auto fieldErrorAgainst = [&](const std::vector<Field32>& fields,
                               const std::vector<Field32>& ref) {
    return pooledFieldError(K, [&](size_t k, double& diff, double& norm) {
      for (size_t i = 0; i < fields[k].size() && i < ref[k].size(); ++i) {
        const std::complex<double> x(fields[k][i]), y(ref[k][i]);
        diff += std::norm(x - y);
        norm += std::norm(y);
      }
    });
  };

  // 1. The reference, 2. stride 1 at --theta-step, 3. the rest.
  std::vector<Field32> refFields = measure(densities[refIndex]);
  const ObjectImages refImages = imagesOf(refFields);
  auto finishDensity = [&](Density& d, const std::vector<Field32>& fields) {
    const ObjectImages images = imagesOf(fields);
    d.recon = imageErrors(images, refImages);
    d.reconMean = meanOf(d.recon);
    d.shape = imageErrors(images, refImages, true);
    d.shapeMean = meanOf(d.shape);
    if (d.source == cgh::SourceModel::Hit) d.fieldError = fieldErrorAgainst(fields, refFields);
    std::vector<cgh::ComplexField> holograms;
    for (const Field32& f : fields) holograms.push_back(toField(f, bs));
    rate(holograms, d.stride, d.thetaStep, d.quality, d.qualityError);
    d.qualityMean = meanOf(d.quality);
    d.qualityErrorMean = meanOf(d.qualityError);
  };
  finishDensity(densities[refIndex], refFields);
  std::vector<Field32> fullFields;
  if (fullIndex != refIndex) {
    fullFields = measure(densities[fullIndex]);
    finishDensity(densities[fullIndex], fullFields);
  }
  const std::vector<Field32>& full = fullIndex != refIndex ? fullFields : refFields;
  for (size_t k : order) {
    if (k == refIndex || k == fullIndex) continue;
    const std::vector<Field32> fields = measure(densities[k]);
    finishDensity(densities[k], fields);
  }

  // 4. Progressive accumulation at stride S.
  std::vector<ProgressivePoint> curve;
  if (S > 0) {
    const size_t count = size_t(S) * size_t(S);
    std::vector<size_t> reconAt;
    for (size_t k = 1; k < count; k *= 2) reconAt.push_back(k);
    reconAt.push_back(count);
    std::vector<Field64> sums(K, Field64(size_t(bs.width) * size_t(bs.height)));
    double elapsed = 0;
    for (size_t i = 0; i < count; ++i) {
      ProgressivePoint pt;
      pt.k = int(i + 1);
      pt.a = int(i / size_t(S));
      pt.b = int(i % size_t(S));
      std::vector<double> secs;
      for (size_t k = 0; k < K; ++k) {
        RenderResult res =
            timedRender(request(base.backend, S, bs.thetaStep, pt.a, pt.b, k, progressiveModel), progress);
        for (size_t n = 0; n < res.field.size() && n < sums[k].size(); ++n)
          sums[k][n] += std::complex<double>(res.field[n]);
        secs.push_back(res.seconds);
      }
      pt.seconds = median(secs);
      elapsed += pt.seconds;
      pt.elapsed = elapsed;
      const double inv = 1.0 / double(i + 1);
      // The hit model converges to stride 1 (spec §6); the cell model to its own full-fan field
      // with the cells of stride S (docs/spec.md §6), which is not the hit field: no field error.
      if (progressiveModel == cgh::SourceModel::Hit)
      pt.fieldError = pooledFieldError(K, [&](size_t k, double& diff, double& norm) {
        for (size_t n = 0; n < sums[k].size() && n < full[k].size(); ++n) {
          const std::complex<double> y(full[k][n]);
          diff += std::norm(sums[k][n] * inv - y);
          norm += std::norm(y);
        }
      });
      if (std::find(reconAt.begin(), reconAt.end(), i + 1) != reconAt.end()) {
        std::vector<cgh::ComplexField> holograms;
        for (size_t k = 0; k < K; ++k) holograms.push_back(toField(sums[k], inv, bs));
        const ObjectImages images = averagedImages(holograms, objects, propagate);
        pt.recon = imageErrors(images, refImages);
        pt.reconMean = meanOf(pt.recon);
        pt.shape = imageErrors(images, refImages, true);
        pt.shapeMean = meanOf(pt.shape);
        // Rated at stride S's detail throughout, so the curve shows what accumulating adds to
        // the image of one frame at S (its first point is the stride-S row of the table).
        std::vector<double> unusedError;
        rate(holograms, S, bs.thetaStep, pt.quality, unusedError);
        pt.qualityMean = meanOf(pt.quality);
      }
      curve.push_back(std::move(pt));
    }
  }
  progress.finish();
  if (ctx) {
    pass.reset();
    throwOnValidationMessages(*ctx);
  }
  if (deviceName.empty()) deviceName = ctx ? ctx->info().name : std::string(backendName(base.backend));

  // What to pick: the fastest density and model whose image reaches each correlation with the
  // true image (the main axis), then the fastest under each reconstruction-error budget.
  const Picks chosen = pickDensities(densities);
  const nlohmann::json& picks = chosen.picks;
  nlohmann::json noiseRatios = nlohmann::json::array();
  const bool noiseDominated = stridedFramesAreNoise(densities, noiseRatios);
  const std::string noiseNote =
      "strided frames are noise-dominated here: the field error at stride s is about sqrt(s^2 - "
      "1), "
      "the mark of rays with independent random phases (the phase cell is finer than the rays' "
      "spacing on the surfaces); a stride-s frame is unbiased but noisy (about s^2 too bright in "
      "intensity), and only accumulating all s^2 offsets converges";

  const bool reduced = bs.width != 1920 || bs.height != 1080 ||
                       std::fabs(bs.thetaStep - 0.01 * 3.14159265358979323846 / 180) > 1e-12;
  const std::string reducedNote =
      reduced
          ? std::to_string(bs.width) + "x" + std::to_string(bs.height) + " samples at " +
                angleText(bs.thetaStep) +
                " is a reduced sweep (the HEO 1080P is 1920x1080 and the paper's step 0.01 deg), "
                "for a quick measurement; --size 1920x1080 --theta-step 0.01deg runs the real one"
          : std::string();

  const std::string jsonPath = o.out + ".json", csvPath = o.out + ".csv", pngPath = o.out + ".png";
  const Sweep sweep{o, bs, baseFan, densities, refIndex, objects, curve, S, progressiveModel,
                    models, K, R, numerical, reduced, deviceName, backendName(base.backend),
                    propagationDevice, detailText, reducedNote, truth, notes};
  const nlohmann::json j = sweep.toJson(picks, noiseDominated, noiseRatios,
                                      {{"json", jsonPath}, {"csv", csvPath}, {"png", pngPath}});
  const std::string jsonText =
      j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";

  const std::string csvText = sweep.csvText();
  const std::vector<uint8_t> png = sweep.chartPng();

  // The three files: all encoded first; a failure removes what was written.
  {
    std::vector<std::string> written;
    try {
      cgh::writeFileAtomically(csvPath, csvText);
      written.push_back(csvPath);
      cgh::writeFileAtomically(
          pngPath, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
      written.push_back(pngPath);
      cgh::writeFileAtomically(jsonPath, jsonText);
    } catch (...) {
      for (const std::string& path : written) {
        std::error_code ec;
        std::filesystem::remove(path, ec);
      }
      throw;
    }
  }

  if (o.json) {
    std::cout << jsonText;
    return 0;
  }

  sweep.printTable(chosen, noiseDominated, noiseNote, jsonPath, csvPath, pngPath);
  return 0;
}

}  // namespace holocast::cli
