// Sampling of one glTF animation sampler at a time t (glTF 2.0 §3.11 and Appendix C).
//
// Contract: times in seconds. Before the first key the first value holds, after the last key the
// last value (clamping); between keys t_k <= t < t_{k+1}:
//   STEP         v_k
//   LINEAR       (1 - s) v_k + s v_{k+1},  s = (t - t_k) / (t_{k+1} - t_k); rotations by slerp
//                along the shortest path (the second key negated when the dot product is < 0)
//   CUBICSPLINE  Hermite: (2s³ - 3s² + 1) v_k + Δ(s³ - 2s² + s) b_k + (-2s³ + 3s²) v_{k+1}
//                + Δ(s³ - s²) a_{k+1}, Δ = t_{k+1} - t_k, with b the out- and a the in-tangents.
// Rotations come out as unit quaternions (x, y, z, w): keys are normalized before slerp and every
// result after (a zero quaternion becomes the identity). Repeated key times (importer-allowed)
// make a jump: the later key of the pair wins, so no interval is ever of zero length.
// Thread safety: pure functions of their arguments; no allocation.
#pragma once

#include <span>

#include "holocast/cgh/scene.h"

namespace holocast::anim {

// t wrapped into [0, duration) when loop is set and duration > 0; otherwise t unchanged.
double animationTime(double t, double duration, bool loop);

// Writes sampler.components values of `sampler` at time t into out (out.size() must be
// sampler.components; a sampler without keys writes nothing). `rotation`: the values are
// quaternions (sampler.components == 4), interpolated and normalized as above.
void sampleAnimation(const cgh::AnimationSampler& sampler, bool rotation, double t,
                     std::span<double> out);

// The unit quaternion (x, y, z, w) between unit quaternions a and b at s in [0, 1], along the
// shortest path.
glm::dvec4 slerpShortest(glm::dvec4 a, glm::dvec4 b, double s);

}  // namespace holocast::anim
