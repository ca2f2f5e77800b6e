// `holocast reconstruct HOLOGRAM... --depth D[,D...] [--eye X,Y | --eyes NxM|paper] [--pupil R]
//  [--average K] --out IMG.png`: what a camera focused at each depth sees through each pupil
// (cgh/reconstruction.h), one PNG per image, a labelled contact sheet IMG.png and IMG.json.
// HOLOGRAM: PREFIX.npy or a kinoform PREFIX.png (each with its PREFIX.json), several of them to
// average their intensities (speckle); or one scene (.gltf/.glb), rendered --average K times
// with seeds seed, seed+1, ... using the render options.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "holocast/runtime/cli/commands.h"

namespace holocast::cli {

struct ReconstructOptions {
  std::vector<std::string> inputs;
  std::vector<std::string> depths;  // lengths
  std::string eye;                  // "X,Y" lengths
  std::string eyes;                 // NxM | paper
  std::string pupil = "0m";         // radius; 0 = the whole aperture (with --eyes: automatic)
  int average = 1;
  std::string averageOver = "seeds";  // seeds | subframes
  std::string out;
  double percentile = 99.5;
  std::string propagation = "vulkan";  // vulkan | cpu
  RenderOptions render;             // for a scene input
  bool json = false;
  // --truth: each image's quality against the scene's true image (cgh/image_quality.h);
  // the scene is the input, or the one named in the hologram's PREFIX.json.
  bool truth = false;
  // --detail: rate at this detail (a length: the blur's FWHM on the image plane) instead of the
  // finest the hologram's density carries, so that holograms of different densities or sizes
  // can be compared at one scale. Empty: cgh::qualityBlur's.
  std::string detail;
};

CLI::App* addReconstructCommand(CLI::App& app, ReconstructOptions& options);
int runReconstructCommand(const ReconstructOptions& options);

}  // namespace holocast::cli
