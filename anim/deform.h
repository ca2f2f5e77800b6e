// Morph targets and skinning of one primitive's vertices (glTF 2.0 §3.7.2.2 and §3.7.3).
//
// Order, as glTF defines it: morph first, in the primitive's object space,
//   p' = p + Σ_i w_i ΔP_i,   n' = n + Σ_i w_i ΔN_i,
// then skin, into world space: S = Σ_k w_k · jointMatrix[j_k] over the vertex's influences
// (every JOINTS_n/WEIGHTS_n set; zero weights skipped), p'' = S p', and the normal by the inverse
// transpose of S's linear part, normalized (a singular S leaves the vertex without a normal).
// Without a skin the output stays in object space (the caller applies the node's world
// transform, in double, as for a rigid mesh). The arithmetic is double; the outputs are rounded
// to float32 once, so a deformed vertex is stored exactly as a static glTF file would store the
// same pose (docs/precision.md: "Deformed vertices"): baking a pose loses nothing.
// Normals come out unnormalized for an unskinned morph (the caller's normal matrix and
// normalization follow) and unit for a skinned one; zero means "no usable normal".
// Thread safety: pure; writes only the caller's spans. No allocation.
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "holocast/cgh/scene.h"

namespace holocast::anim {

// jointMatrix[j] = world(skin.joints[j]) * skin.inverseBind[j].
void skinJointMatrices(const cgh::Scene& scene, const cgh::Skin& skin, std::span<glm::dmat4> jointMatrix);

// Deforms primitive p. weights: the node's morph weights (empty or all zero: no morphing);
// jointMatrix: the node's skin's joint matrices (empty: no skinning; otherwise every joint
// number of p must be < jointMatrix.size()). positions and normals: p.positions.size() each
// (normals may be empty when p has none).
void deformPrimitive(const cgh::Primitive& p, std::span<const double> weights,
                     std::span<const glm::dmat4> jointMatrix, std::span<glm::vec3> positions,
                     std::span<glm::vec3> normals);

}  // namespace holocast::anim
