// Image quality of a hologram as a viewer judges it: its reconstruction at an object's depth,
// seen through a pupil, against the scene's true image seen from the same place.
//
// The true image (trueImage): for each pixel of the reconstruction plane z = −D (spec §1
// centres), the ray from the pupil's centre through that point; its nearest hit's intensity
// I = A² of spec §3 (ambient + Lambert, texture luminance), no wave, no random phase, times the
// fraction of the pupil's samples that can see the point at all (those within the fan's θmax of
// it: a square of half-side depth·tan θmax on the hologram), since a point's blurred image
// carries energy in proportion to the samples that send its wave. It is what a pinhole camera
// at the pupil centre sees through the SLM's viewing zone, drawn on the plane it is focused on,
// so it lines up with cgh::reconstructIntensity through the same pupil (an object point at
// depth D shows at its own (x, y); nearer and farther points at their perspective positions).
//
// The comparison (compareImages): both images are blurred by the same Gaussian, whose FWHM is
// the finest detail that the hologram's density can carry (qualityBlur: the strided fan's hit
// spacing at that depth, D·s·Δθ, or the pupil's diffraction limit λD/2R, or 2 pitches, the
// largest), which also averages the speckle as an eye does. Then, over the region (the pixels
// of the object's image, or the whole plane), the normalised (Pearson) correlation
// ρ = cov(R, T) / (σ_R σ_T), and the error e = ‖aR − T‖/‖T‖ with the best scale a = ⟨R,T⟩/⟨R,R⟩
// (brightness is arbitrary in a reconstruction). ρ = 1, e = 0: the hologram shows the scene as
// sharply as its density allows; a speckle haze with no shape has ρ near 0 and e near 1.
// Thread safety: pure functions.
#pragma once

#include <span>
#include <vector>

#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/reconstruction.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::cgh {

// The scene's intensity image on the plane z = −depth, width × height pixels at the hologram's
// pitch, seen from the pupil's centre (see above). Misses are 0.
std::vector<double> trueImage(const SceneGeometry& geometry, const Bvh& bvh,
                              const HologramSettings& settings, double depth, const Pupil& pupil);

// FWHM (metres) of the comparison's Gaussian for a hologram of these settings, reconstructed at
// `depth` through a pupil of radius `pupilRadius` (0 = the whole aperture).
double qualityBlur(const HologramSettings& settings, double depth, double pupilRadius);

// A separable Gaussian blur of an image, with the given FWHM in pixels (edges clamp).
std::vector<double> gaussianBlur(std::span<const double> image, int width, int height,
                                 double fwhmPixels);

struct ImageQuality {
  double correlation = 0;  // Pearson ρ of the blurred images over the region (NaN: the truth
                           // has no contrast there, so there is no shape to match)
  double error = 1;        // ‖aR − T‖ / ‖T‖ with the best scale a
  double blurMetres = 0;   // FWHM of the Gaussian both images were blurred with
  size_t pixels = 0;       // in the region
};

// Region: pixels [x0, x1) × [y0, y1) (clipped to the image); x1 <= x0 means the whole image.
struct PixelRegion {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

ImageQuality compareImages(std::span<const double> reconstruction, std::span<const double> truth,
                           int width, int height, double pitch, double blurMetres,
                           const PixelRegion& region = {});

// The pupil the quality measure looks through by default: centred, radius 2 mm (an eye's, and
// a camera's at the paper's distances), at most a quarter of the aperture's shorter side.
Pupil qualityPupil(const HologramSettings& settings);

}  // namespace holocast::cgh
