#include "holocast/runtime/cli/reconstruct_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "holocast/gpu/propagation_pass.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_input.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/image_quality.h"
#include "holocast/cgh/progress.h"
#include "holocast/cgh/reconstruction.h"
#include "holocast/cgh/units.h"

namespace holocast::cli {

namespace {

// The render request that made a hologram file, from its PREFIX.json (spec §8 and the
// placement fields renderMetadata writes), for --truth.
RenderRequest requestFromMetadata(const std::string& hologramPath) {
  std::filesystem::path json = hologramPath;
  json.replace_extension(".json");
  std::ifstream in(json);
  if (!in) throw Error(ErrorKind::Input, json.string() + ": cannot open it (--truth reads the hologram's metadata)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::Input, json.string() + ": " + e.what());
  }
  try {
    RenderRequest q;
    q.scenePath = j.at("scene").get<std::string>();
    // The JSON keeps the scene path as the render was given it (spec §8).
    if (!std::filesystem::exists(q.scenePath))
      throw Error(ErrorKind::Input, json.string() + ": --truth: its scene '" + q.scenePath +
                                        "' is not found from this folder; run reconstruct where the render ran");
    auto& s = q.settings;
    s.width = j.at("width");
    s.height = j.at("height");
    s.pitch = j.at("pitch_m");
    s.wavelength = j.at("wavelength_m");
    s.thetaStep = j.at("theta_step_rad");
    s.stride = j.at("stride");
    s.ka = j.value("ka", 0.2);
    s.kd = j.value("kd", 0.8);
    s.phaseCell = j.value("phase_cell_m", 0.0);
    s.source = j.value("source", std::string("hit")) == "cell" ? cgh::SourceModel::Cell
                                                               : cgh::SourceModel::Hit;
    q.placement.fitDistance = j.value("fit_m", 0.0);
    q.placement.cameraName = j.value("camera", std::string());
    q.timeSeconds = j.value("time_s", 0.0);
    q.animation = anim::AnimationSelection::parse(j.value("animation", std::string()));
    q.animation.loop = j.value("loop", false);
    return q;
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::Input, json.string() + ": --truth needs the scene and its placement: " + e.what());
  }
}

bool isScene(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".gltf" || ext == ".glb";
}

std::string millimetres(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%gmm", metres * 1e3);
  return buf;
}

}  // namespace

CLI::App* addReconstructCommand(CLI::App& app, ReconstructOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "reconstruct",
      "What a camera focused at a depth sees through a pupil on the hologram (numerical "
      "reconstruction by band-limited angular-spectrum propagation)");
  cmd->add_option("hologram", o.inputs,
                  "PREFIX.npy or kinoform PREFIX.png (with PREFIX.json), several to average; or "
                  "one scene (.gltf/.glb) to render")
      ->required();
  cmd->add_option("--depth", o.depths, "Focus distance(s) in front of the hologram, lengths "
                                       "(several: a focal stack), e.g. --depth 125mm,175mm")
      ->required()
      ->delimiter(',');
  cmd->add_option("--eye", o.eye, "Pupil centre X,Y on the hologram, lengths (default 0,0)");
  cmd->add_option("--eyes", o.eyes, "A grid of pupils NxM, or paper (top, bottom, left, right)");
  cmd->add_option("--pupil", o.pupil, "Pupil radius, a length (default: the whole aperture; "
                                      "with --eyes, the largest that does not overlap)");
  cmd->add_option("--average", o.average,
                  "For a scene: render K holograms with seeds seed..seed+K-1 and average the "
                  "reconstructed intensities (speckle)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--average-over", o.averageOver,
                  "seeds (independent random phases, default) | subframes (the first K offsets "
                  "of progressive accumulation at the render's stride, one seed)")
      ->check(CLI::IsMember({"seeds", "subframes"}));
  cmd->add_option("--out", o.out, "Contact sheet IMG.png; each image is IMG-DEPTH-EYE.png")->required();
  cmd->add_option("--percentile", o.percentile,
                  "Tone mapping: white is this percentile of all images' intensities (default 99.5)")
      ->check(CLI::Range(1.0, 100.0));
  cmd->add_option("--propagation", o.propagation, "vulkan (VkFFT, default) | cpu (KISS FFT)")
      ->check(CLI::IsMember({"vulkan", "cpu"}));
  cmd->add_flag("--json", o.json, "Print the result as JSON");
  cmd->add_flag("--truth", o.truth,
                "Also draw the scene's true image seen from each pupil (IMG-DEPTH-EYE-truth.png) and "
                "rate each reconstruction against it: correlation and error at the detail the "
                "hologram's density carries (the scene: the input, or the hologram's JSON)");
  cmd->add_option("--detail", o.detail,
                  "With --truth: rate at this detail, a length (the blur's FWHM; default: the finest "
                  "the density carries), e.g. to compare holograms of different densities at one scale");
  addHologramOptions(cmd, o.render);
  return cmd;
}

int runReconstructCommand(const ReconstructOptions& o) {
  if (o.out.size() < 5 || o.out.substr(o.out.size() - 4) != ".png")
    throwUsage("--out: '" + o.out + "' must name a .png file");
  if (!o.detail.empty() && !o.truth) throwUsage("--detail: rates the --truth comparison; add --truth");
  const double detail = o.detail.empty() ? 0.0 : cgh::parseLength(o.detail, "--detail");
  if (!o.detail.empty() && !(detail > 0)) throwUsage("--detail: must be a positive length");
  std::vector<double> depths;
  for (const std::string& d : o.depths) {
    depths.push_back(cgh::parseLength(d, "--depth"));
    if (!(depths.back() > 0)) throwUsage("--depth: must be a positive length");
  }
  const double radius = cgh::parseLength(o.pupil, "--pupil");
  if (radius < 0) throwUsage("--pupil: must not be negative");
  if (!o.eye.empty() && !o.eyes.empty()) throwUsage("--eye and --eyes: give one of them");

  // The holograms whose reconstructed intensities are averaged.
  std::vector<cgh::ComplexField> holograms;
  const bool scene = o.inputs.size() == 1 && isScene(o.inputs[0]);
  if (scene) {
    RenderRequest q = makeRequest(o.render, o.inputs[0]);
    q.progress = cgh::stderrIsTerminal();
    const int stride = q.settings.stride;
    if (o.averageOver == "subframes" && o.average > stride * stride)
      throwUsage("--average: stride " + std::to_string(stride) + " has " +
                 std::to_string(stride * stride) + " sub-frames, not " + std::to_string(o.average));
    for (int k = 0; k < o.average; ++k) {
      if (o.averageOver == "subframes") {
        q.settings.offsetA = k / stride;
        q.settings.offsetB = k % stride;
      } else {
        q.settings.seed = o.render.seed + unsigned(k);
      }
      RenderResult r = runRender(q);
      cgh::ComplexField f;
      f.width = r.width;
      f.height = r.height;
      f.pitch = q.settings.pitch;
      f.wavelength = q.settings.wavelength;
      f.values.assign(r.field.begin(), r.field.end());
      holograms.push_back(std::move(f));
    }
  } else {
    if (o.average != 1)
      throwUsage("--average: only for a scene; to average holograms, give several files");
    for (const std::string& path : o.inputs) {
      if (isScene(path)) throwUsage("hologram: give one scene, or hologram files only");
      holograms.push_back(cgh::loadHologram(path));
      const auto& a = holograms.front();
      const auto& b = holograms.back();
      if (a.width != b.width || a.height != b.height || a.pitch != b.pitch || a.wavelength != b.wavelength)
        throwUsage("hologram: " + path + " differs in size, pitch or wavelength from " + o.inputs[0]);
    }
  }
  const cgh::ComplexField& first = holograms.front();

  std::vector<cgh::Pupil> pupils;
  if (!o.eyes.empty()) {
    pupils = cgh::eyePupils(o.eyes, first.width, first.height, first.pitch, radius);
  } else {
    cgh::Pupil p;
    p.radius = radius;
    p.label = "centre";
    if (!o.eye.empty()) {
      const size_t comma = o.eye.find(',');
      if (comma == std::string::npos) throwUsage("--eye: '" + o.eye + "' is not X,Y");
      p.x = cgh::parseLength(o.eye.substr(0, comma), "--eye");
      p.y = cgh::parseLength(o.eye.substr(comma + 1), "--eye");
      p.label = "eye";
    }
    pupils.push_back(p);
  }

  std::unique_ptr<gpu::VulkanContext> ctx;
  std::unique_ptr<gpu::PropagationPass> pass;
  cgh::Propagator propagate;
  std::string propagationDevice = "cpu (KISS FFT, float)";
  if (o.propagation == "vulkan") {
    ctx = std::make_unique<gpu::VulkanContext>(o.render.device, validationRequested());
    // Without double on the device (VkFFT's transforms are double) the CPU's KISS FFT does it.
    if (!ctx->info().float64)
      propagationDevice = "cpu (KISS FFT, float; " + ctx->info().name + " without shaderFloat64)";
  }
  if (o.propagation == "vulkan" && ctx->info().float64) {
    pass = std::make_unique<gpu::PropagationPass>(*ctx, first.width, first.height);
    propagate = [&](const cgh::ComplexField& f, double z) { return pass->propagate(f, z); };
    propagationDevice = ctx->info().name + " (VkFFT, double)";
  } else {
    propagate = [](const cgh::ComplexField& f, double z) { return cgh::propagate(f, z); };
  }

  struct Image {
    double depth;
    const cgh::Pupil* pupil;
    std::vector<double> intensity;
  };
  std::vector<Image> images;
  cgh::ProgressBar bar("reconstruct", cgh::stderrIsTerminal());
  const size_t total = depths.size() * pupils.size() * holograms.size();
  size_t done = 0;
  for (double depth : depths)
    for (const cgh::Pupil& pupil : pupils) {
      Image image{depth, &pupil, std::vector<double>(size_t(first.width) * size_t(first.height), 0.0)};
      for (const cgh::ComplexField& h : holograms) {
        const std::vector<double> one = cgh::reconstructIntensity(h, depth, pupil, propagate);
        for (size_t k = 0; k < one.size(); ++k) image.intensity[k] += one[k] / double(holograms.size());
        bar.update(double(++done) / double(total));
      }
      images.push_back(std::move(image));
    }
  bar.finish();
  if (ctx) {
    pass.reset();
    throwOnValidationMessages(*ctx);
  }

  // --truth: the scene as the hologram saw it, and each image rated against its true image.
  std::vector<std::vector<double>> truths;
  std::vector<cgh::ImageQuality> qualities;
  if (o.truth) {
    RenderRequest q = scene ? makeRequest(o.render, o.inputs[0]) : requestFromMetadata(o.inputs[0]);
    if (q.settings.width != first.width || q.settings.height != first.height)
      throw Error(ErrorKind::Input, o.inputs[0] + ": its JSON's size differs from the field's");
    const cgh::SceneGeometry geometry = loadRenderGeometry(q);
    const cgh::Bvh bvh = cgh::buildBvh(geometry.position);
    for (const Image& image : images) {
      truths.push_back(cgh::trueImage(geometry, bvh, q.settings, image.depth, *image.pupil));
      const double blur =
          detail > 0 ? detail : cgh::qualityBlur(q.settings, image.depth, image.pupil->radius);
      qualities.push_back(cgh::compareImages(image.intensity, truths.back(), first.width,
                                                 first.height, first.pitch, blur));
    }
  }

  std::vector<std::vector<double>> all;
  for (const Image& image : images) all.push_back(image.intensity);
  const double white = cgh::whiteLevel(all, o.percentile);
  const std::string stem = o.out.substr(0, o.out.size() - 4);
  std::vector<cgh::GrayImage> tiles;
  std::vector<std::string> labels;
  nlohmann::json list = nlohmann::json::array();
  for (const Image& image : images) {
    cgh::GrayImage tile{first.width, first.height, cgh::toneMap(image.intensity, white)};
    const std::string path = stem + "-" + millimetres(image.depth) + "-" + image.pupil->label + ".png";
    cgh::writeGrayPng(path, tile.pixels, tile.width, tile.height);
    tiles.push_back(std::move(tile));
    labels.push_back(millimetres(image.depth) + " " + image.pupil->label);
    double mean = 0;
    for (double v : image.intensity) mean += v / double(image.intensity.size());
    nlohmann::json entry = {{"file", path},
                    {"depth_m", image.depth},
                    {"pupil", {{"x_m", image.pupil->x}, {"y_m", image.pupil->y}, {"radius_m", image.pupil->radius}, {"label", image.pupil->label}}},
                    {"mean_intensity", mean}};
    if (o.truth) {
      const size_t k = list.size();
      const std::vector<double>& truth = truths[k];
      const double truthWhite = cgh::whiteLevel(std::span(&truth, 1), 100.0);
      const std::string truthPath = stem + "-" + millimetres(image.depth) + "-" + image.pupil->label + "-truth.png";
      cgh::writeGrayPng(truthPath, cgh::toneMap(truth, truthWhite > 0 ? truthWhite : 1.0),
                            first.width, first.height);
      entry["truth_file"] = truthPath;
      entry["quality"] = {{"correlation", qualities[k].correlation},
                          {"error", qualities[k].error},
                          {"blur_fwhm_m", qualities[k].blurMetres}};
    }
    list.push_back(entry);
  }
  const int columns = int(pupils.size() > 1 ? pupils.size() : std::min<size_t>(depths.size(), 4));
  const cgh::GrayImage sheet = cgh::contactSheet(tiles, labels, columns);
  cgh::writeGrayPng(o.out, sheet.pixels, sheet.width, sheet.height);
  nlohmann::json j = {{"inputs", o.inputs},
                      {"holograms_averaged", holograms.size()},
                      {"width", first.width},
                      {"height", first.height},
                      {"pitch_m", first.pitch},
                      {"wavelength_m", first.wavelength},
                      {"propagation", propagationDevice},
                      {"tone_map", {{"rule", "255 * min(1, I / white)^(1/2.2), one white for all images"},
                                    {"percentile", o.percentile},
                                    {"white", white}}},
                      {"contact_sheet", o.out},
                      {"images", list}};
  cgh::writeFileAtomically(stem + ".json", j.dump(2) + "\n");
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("reconstructed %zu image(s) from %zu hologram(s) on %s; white = %.3g (%.1f%%)\n",
                images.size(), holograms.size(), propagationDevice.c_str(), white, o.percentile);
    for (size_t k = 0; k < qualities.size(); ++k)
      std::printf("  %s %s: correlation %.3f, error %.3f with the true image (at %.0f um detail)\n",
                  millimetres(images[k].depth).c_str(), images[k].pupil->label.c_str(),
                  qualities[k].correlation, qualities[k].error, qualities[k].blurMetres * 1e6);
    std::printf("wrote %s, %s-*.png, %s.json\n", o.out.c_str(), stem.c_str(), stem.c_str());
  }
  return 0;
}

}  // namespace holocast::cli
