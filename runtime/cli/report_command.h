// `holocast report SCENE [render options] [--strides 10,5,3,2,1] [--theta-steps A,...]
//  [--average K] [--repeat R] [--progressive S] [--no-numerical] [--out PREFIX] [--json]`:
// error against run time for a sweep of angular densities, so that a user can pick a quality.
//
// The sweep (spec §6): each stride of --strides at --theta-step, plus each --theta-steps value at
// stride 1; stride 1 at --theta-step and the full-quality reference (stride 1 at the finest theta
// step of the sweep, source hit) are always measured; each for every model of --sources (SPEC
// §5b: hit, cell; the cell with --phase-cell auto, sized for its stride). For each density and
// model, on the chosen backend/device:
//   - image quality, the main axis (cgh/image_quality.h): per object, the K-seed averaged
//     reconstruction through the quality pupil at the object's depth against the scene's true
//     image seen from the pupil, blurred to the detail the density carries; the normalised
//     correlation and the error, inside the object's image; the mean over objects;
//   - time per frame: the median of runRender's `seconds` (the hologram computation alone) over
//     the K seeds × R repeats rendered at that density;
//   - reconstruction error, per object and their mean: the K-seed speckle-averaged intensity
//     reconstructed (whole aperture) at the object's depth, against the same for the reference,
//     sqrt(Σ (I − I_ref)²) / sqrt(Σ I_ref²) over the pixels of the object's image. An object is a
//     mesh instance (SceneGeometry phaseId): depth −(centre z of its triangles' bounds), image the
//     pixels (spec §1 centres) inside its lateral bounds, clipped to the window;
//   - field error: ‖H − H_ref‖ / ‖H_ref‖, pooled over the K seeds (each against the same seed);
//     for the hit model only (a cell-model field is a different field, its sources elsewhere);
//   - numerical error: ‖H_vulkan − H_cpu‖ / ‖H_cpu‖ at the same density, first seed, against
//     the double-precision CPU reference (none with --backend cpu or --no-numerical).
// The progressive curve (stride S, default the coarsest stride ≤ 5 of the sweep, 0 = none):
// sub-frames at offsets (a, b) in row-major order (k − 1 = a·S + b), their running mean per
// seed, against the cumulative time (median over seeds of each sub-frame's seconds): its field
// error against stride 1 at --theta-step (spec §6: exactly the mean of the S² sub-frames), and
// the reconstruction error against the reference at k = 1, 2, 4, 8, … and S².
// Outputs: a table on stdout (or, with --json, the JSON), PREFIX.json, PREFIX.csv and PREFIX.png
// (log-log chart of every error against time per frame).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "holocast/runtime/cli/commands.h"

namespace holocast::cli {

struct ReportOptions {
  std::string scene;
  RenderOptions render;  // size 128x96 and theta step 0.05deg by default (a quick sweep)
  std::vector<int> strides{10, 5, 3, 2, 1};
  std::vector<std::string> sources{"hit", "cell"};  // spec §5b models, each at every stride
  std::vector<std::string> thetaSteps;  // angles, each at stride 1
  int average = 2;                      // K seeds: seed, seed+1, ...
  // The detail the image quality is rated at: "common" (one for the whole sweep, the coarsest
  // density's), "density" (each density's finest), or a length.
  std::string detail = "common";
  int repeat = 1;                       // R renders per seed, for the median time
  int progressive = -1;                 // S; -1: automatic, 0: none
  std::string progressiveSource = "hit";  // the progressive curve's model
  std::string out = "report";
  bool noNumerical = false;  // skip the CPU reference renders
  bool json = false;
  ReportOptions();
};

CLI::App* addReportCommand(CLI::App& app, ReportOptions& options);
int runReportCommand(const ReportOptions& options);

}  // namespace holocast::cli
