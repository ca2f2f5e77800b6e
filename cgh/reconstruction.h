// Numerical reconstruction: what a camera focused at a distance D in front of the hologram sees
// through a circular pupil on the hologram plane, standing in for the paper's camera (its
// Figures 4 and 5).
//
// Model: the pupil (a circle of radius R centred at (x, y) on the hologram, spec §1 coordinates;
// R = 0: the whole aperture) masks the field, which is then propagated to the plane z = −D
// (cgh/propagation.h: a hologram's object at depth D refocuses there). The image is |U|² on
// the hologram's own grid at that plane: an object point at (x, y, −D) in focus shows at the
// pixel of (x, y). A pupil off-centre sees the scene from its own position, so occlusion and
// motion parallax show as in a camera placed there.
// Speckle: the random phase field (spec §5) makes every reconstruction speckled; averaging the
// intensities of K holograms with independent seeds (or of the K sub-frames of progressive
// accumulation) reduces the speckle contrast by about √K.
// Tone mapping (so that images are comparable): one white level for a whole set of images, the
// `percentile`th percentile of all their pixels' intensities (default 99.5); a pixel shows
// 255 · min(1, I / white)^(1/2.2), the 2.2 gamma of a display.
// Thread safety: pure functions; the Propagator decides where the FFTs run.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "holocast/cgh/propagation.h"

namespace holocast::cgh {

struct Pupil {
  double x = 0, y = 0;  // centre on the hologram plane, metres (spec §1)
  double radius = 0;    // metres; 0 = the whole aperture
  std::string label;    // for file names and the contact sheet ("centre", "top", "r1c2")
};

// Pupils for `--eyes`: "NxM" (N columns, M rows, centres on a grid spanning the aperture, each
// of radius `radius`, or, for radius 0, of the largest radius at which neighbours do not
// overlap), or "paper" (the paper's Figure 5: top, bottom, left and right, centred half-way
// between the aperture's centre and its edge along the shorter side, a = min(W, H)·p/4 from the
// centre, of radius 0.7·a unless given, so that none overlaps another or leaves the aperture).
// Throws Error(Usage) for another spec or a pupil that would leave the aperture.
std::vector<Pupil> eyePupils(const std::string& spec, int width, int height, double pitch,
                             double radius);

// Propagates a field by a signed distance (cgh::propagate, or the GPU's PropagationPass).
using Propagator = std::function<ComplexField(const ComplexField&, double distance)>;

// The field masked by the pupil (samples whose centre is farther than R from (x, y) set to 0).
ComplexField applyPupil(const ComplexField& hologram, const Pupil& pupil);

// |U|² at z = −depth through the pupil: width × height intensities, row 0 at the top.
std::vector<double> reconstructIntensity(const ComplexField& hologram, double depth,
                                         const Pupil& pupil, const Propagator& propagate);

// The white level of a set of intensity images: the percentile (0, 100] of all their pixels.
double whiteLevel(std::span<const std::vector<double>> images, double percentile = 99.5);
// 8-bit gray by the rule above.
std::vector<uint8_t> toneMap(std::span<const double> intensity, double white);

// A labelled contact sheet: tiles (8-bit gray, all tileWidth × tileHeight) in rows of `columns`,
// each with its label written under it. Returns the sheet's gray pixels and sets its size.
struct GrayImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;
};
GrayImage contactSheet(const std::vector<GrayImage>& tiles, const std::vector<std::string>& labels,
                       int columns);

}  // namespace holocast::cgh
