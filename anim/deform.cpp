// glTF 2.0 §3.7.2.2 (morph targets) and §3.7.3 (skins); see anim/deform.h.
#include "holocast/anim/deform.h"

#include <cmath>

namespace holocast::anim {

using cgh::MorphTarget;
using cgh::Node;
using cgh::Primitive;
using cgh::Scene;
using cgh::Skin;

void skinJointMatrices(const Scene& scene, const Skin& skin, std::span<glm::dmat4> jointMatrix) {
  for (size_t j = 0; j < skin.joints.size() && j < jointMatrix.size(); ++j)
    jointMatrix[j] = scene.nodes[size_t(skin.joints[j])].world * skin.inverseBind[j];
}

void deformPrimitive(const Primitive& p, std::span<const double> weights,
                     std::span<const glm::dmat4> jointMatrix, std::span<glm::vec3> positions,
                     std::span<glm::vec3> normals) {
  const size_t vertices = p.positions.size();
  const bool withNormals = !p.normals.empty() && normals.size() == vertices;
  // Only the targets with a non-zero weight cost anything.
  size_t activeTargets = 0;
  for (size_t i = 0; i < weights.size() && i < p.targets.size(); ++i)
    if (weights[i] != 0) ++activeTargets;
  const bool skinned = !jointMatrix.empty() && p.influenceSets > 0;
  const size_t influences = size_t(p.influenceSets) * 4;

  for (size_t v = 0; v < vertices; ++v) {
    glm::dvec3 position(p.positions[v]);
    glm::dvec3 normal = withNormals ? glm::dvec3(p.normals[v]) : glm::dvec3(0.0);
    if (activeTargets > 0) {
      for (size_t i = 0; i < weights.size() && i < p.targets.size(); ++i) {
        const double w = weights[i];
        if (w == 0) continue;
        const MorphTarget& target = p.targets[i];
        if (!target.positions.empty()) position += w * glm::dvec3(target.positions[v]);
        if (withNormals && !target.normals.empty()) normal += w * glm::dvec3(target.normals[v]);
      }
    }
    if (skinned) {
      // S = Σ w_k J_k: only its affine 3x4 part (the last row of a joint matrix is 0 0 0 1).
      glm::dvec3 a(0.0), b(0.0), c(0.0), d(0.0);  // columns
      const uint16_t* joint = p.joints.data() + v * influences;
      const float* weight = p.weights.data() + v * influences;
      for (size_t k = 0; k < influences; ++k) {
        if (weight[k] == 0) continue;
        const double w = weight[k];
        const glm::dmat4& j = jointMatrix[joint[k]];
        a += w * glm::dvec3(j[0]);
        b += w * glm::dvec3(j[1]);
        c += w * glm::dvec3(j[2]);
        d += w * glm::dvec3(j[3]);
      }
      position = a * position.x + b * position.y + c * position.z + d;
      if (withNormals) {
        // The inverse transpose up to a positive factor: the cofactor matrix times sign(det)
        // (inverse^T = cofactor / det), so no division before the normalization.
        const glm::dvec3 ca = glm::cross(b, c), cb = glm::cross(c, a), cc = glm::cross(a, b);
        const double det = glm::dot(a, ca);
        glm::dvec3 n(0.0);
        if (det != 0 && std::isfinite(det)) {
          // cofactor(S) has columns ca, cb, cc: cofactor · n = ca·n.x + cb·n.y + cc·n.z.
          n = ca * normal.x + cb * normal.y + cc * normal.z;
          if (det < 0) n = -n;
          const double length = glm::length(n);
          n = length > 0 && std::isfinite(length) ? n / length : glm::dvec3(0.0);
        }
        normal = n;
      }
    }
    positions[v] = glm::vec3(position);
    if (withNormals) normals[v] = glm::vec3(normal);
  }
}

}  // namespace holocast::anim
