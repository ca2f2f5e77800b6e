// The holocast subcommands: options (as typed, with units) and what runs them.
#pragma once

#include "holocast/cgh/hologram_settings.h"

#include <string>

#include <CLI/CLI.hpp>

namespace holocast::cli {

const char* version();

// The point-source model that --source auto picks for a stride (spec §5b, docs/phase-field.md).

// A scene that holocast ships (the README render's pyramids.gltf, the benches' Fox.glb and
// CesiumMan.glb), by file name: from $HOLOCAST_DATA_DIR/scenes, else share/holocast/scenes beside
// the executable (the build tree) or above it (../share/holocast/scenes, an install). Throws
// Error(Input) naming where it looked when none has it.
std::string shippedScene(const std::string& file);

struct RenderOptions {
  std::string scene, out;
  // size and pitch empty: the --slm profile's, else 1920x1080 and 8um (the HEO 1080P).
  std::string size, pitch, wavelength = "635nm", thetaStep = "0.01deg";
  std::string quality = "interactive";
  int stride = -1;  // -1: from --quality
  std::string offset = "0,0";
  std::string phaseField = "lattice", phaseCell = "auto";
  std::string source = "auto";  // spec §5b: hit | cell | auto (by stride: defaultSource)
  unsigned seed = 1;
  std::string camera;
  double ka = 0.2, kd = 0.8;
  std::string backend = "auto", device;
  std::string kernel = "auto";  // --kernel: a name of kernelNames() (render_job.h)
  std::string fit;
  std::string tMin;  // hidden
  int maxTileRows = 0;
  bool force = false;
  std::string time = "0s";
  std::string animation;
  bool loop = false;
  // The SLM: a profile, and the encoding options of stream/record (addSlmOptions).
  std::string slm, lut, correction, blaze, lens, packing;
  std::string planes = "repeat";  // bitplane and plm frames: repeat | cycle
  double correction2pi = 0;  // correction image level that means 2π (0: its full range)
};

struct InfoOptions {
  bool json = false;
  bool monitors = false;  // --monitors: the display sink's monitors instead of the Vulkan devices
  bool slms = false;      // --slms: the built-in SLM profiles
};

struct BenchOptions {
  std::string scene;
  RenderOptions render;
  int repeat = 1;
  bool json = false;
  // --anim: the animation runtime's pose + update + refit per frame against a full rebuild.
  bool anim = false;
  int copies = 0;         // 0: enough copies of the scene for 100k triangles
  int frames = 0;         // 0: the mode's default (--anim 120, --stream 10, --soak 20000)
  // --stream: the frame loop's stages and its overhead beyond the hologram pass.
  bool stream = false;
  // --soak: resident memory and open files over a long stream (frame 1000 against the last).
  bool soak = false;
  // --kernels LIST: the kernels timed side by side (names of benchKernels(), bench_kernels.cpp);
  // empty: every one available (or the one --kernel / --backend names).
  std::string kernels;
  // --scaling: 480x270 interactive on 12, 576, ~5k and ~100k triangles, for each kernel.
  bool scaling = false;
  // The plain kernel's cap in ray-triangle tests: above it, it is timed on part of the samples
  // (all cost the same), or skipped when even 64 samples exceed 4x the cap.
  double plainCap = 2e9;
  // --no-fp64: time each exact GPU kernel also as its float-float variant (rows "per-ray
  // (float-float)", "coherent (float-float)"), on the same device.
  bool noFp64 = false;
  bool noAccuracy = false;  // --no-accuracy: skip the ||dH||/||H|| of each kernel vs the CPU
};

struct RenderRequest;
// The options that define a hologram (render, bench, reconstruct of a scene) and their parsing.
void addHologramOptions(CLI::App* cmd, RenderOptions& options);
RenderRequest makeRequest(const RenderOptions& options, const std::string& scene);
// --lut, --correction, --correction-2pi, --blaze, --lens, --packing, --planes (the SLM encoding
// of a stream).
void addSlmOptions(CLI::App* cmd, RenderOptions& options);

CLI::App* addRenderCommand(CLI::App& app, RenderOptions& options);
CLI::App* addInfoCommand(CLI::App& app, InfoOptions& options);
CLI::App* addBenchCommand(CLI::App& app, BenchOptions& options);

int runRenderCommand(const RenderOptions& options);
int runInfoCommand(const InfoOptions& options);
int runBenchCommand(const BenchOptions& options);
// bench_kernels.cpp: every kernel on one scene (the default bench), and the scaling bench.
int runKernelsBench(const BenchOptions& options);
int runScalingBench(const BenchOptions& options);
// The names of the kernels the bench times by default, comma-separated.
std::string benchKernelList();

}  // namespace holocast::cli
