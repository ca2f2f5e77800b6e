// See anim/bake_pose.h.
#include "holocast/anim/bake_pose.h"

#include <algorithm>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "holocast/anim/deform.h"
#include "holocast/cgh/error.h"

namespace holocast::anim {

void bakePose(const cgh::Scene& posed, cgh::GltfBuilder& builder) {
  std::vector<int> material(posed.materials.size());
  for (size_t m = 0; m < posed.materials.size(); ++m) {
    const cgh::Material& source = posed.materials[m];
    if (source.baseColorTexture >= 0)
      throwUsage("bake: material '" + source.name + "' is textured; textures are not baked");
    // glTF's emissiveFactor is at most 1 per channel; a larger one (which the importer lets
    // through) goes into the strength, so that their product stays.
    glm::dvec3 emissive = source.emissiveFactor;
    double strength = source.emissiveStrength;
    const double peak = std::max({emissive.r, emissive.g, emissive.b});
    if (peak > 1) {
      emissive /= peak;
      strength *= peak;
    }
    material[m] = builder.addMaterial(cgh::MaterialData{.name = source.name,
                                                        .baseColorFactor = source.baseColorFactor,
                                                        .texture = -1,
                                                        .emissiveFactor = emissive,
                                                        .emissiveStrength = strength});
  }
  std::vector<int> light(posed.lights.size());
  for (size_t l = 0; l < posed.lights.size(); ++l) {
    const cgh::Light& source = posed.lights[l];
    light[l] = builder.addLight(cgh::LightData{.name = source.name,
                                               .point = source.type == cgh::LightType::Point,
                                               .color = source.color,
                                               .intensity = source.intensity,
                                               .range = source.range,
                                               .spot = source.type == cgh::LightType::Spot,
                                               .innerConeAngle = source.innerConeAngle,
                                               .outerConeAngle = source.outerConeAngle});
  }
  std::vector<int> camera(posed.cameras.size());
  for (size_t c = 0; c < posed.cameras.size(); ++c) camera[c] = builder.addCamera(posed.cameras[c].name);

  for (const cgh::Node& node : posed.nodes) {
    cgh::NodeData out;
    out.name = node.name;
    out.useMatrix = true;
    out.matrix = node.world;
    if (node.camera >= 0) out.camera = camera[size_t(node.camera)];
    if (node.light >= 0) out.light = light[size_t(node.light)];
    if (node.mesh >= 0) {
      const cgh::Mesh& mesh = posed.meshes[size_t(node.mesh)];
      std::vector<glm::dmat4> joints;
      if (node.skin >= 0) {
        const cgh::Skin& skin = posed.skins[size_t(node.skin)];
        joints.resize(skin.joints.size());
        skinJointMatrices(posed, skin, joints);
        out.matrix = glm::dmat4(1.0);  // skinned vertices are in world space
      }
      std::vector<cgh::MeshData> primitives;
      for (const cgh::Primitive& p : mesh.primitives) {
        if (p.indices.size() < 3) continue;
        cgh::MeshData data;
        data.name = mesh.name;
        data.positions.resize(p.positions.size());
        data.normals.resize(p.normals.size());
        deformPrimitive(p, node.weights, joints, data.positions, data.normals);
        data.restPositions = p.restPositions.empty() ? p.positions : p.restPositions;
        data.indices = p.indices;
        data.indexComponentBytes = 4;
        data.material = p.material >= 0 ? material[size_t(p.material)] : -1;
        primitives.push_back(std::move(data));
      }
      if (!primitives.empty()) out.mesh = builder.addMesh(std::move(primitives));
    }
    // A mesh node without triangles, or a bare node, is left out: it changes nothing.
    if (out.mesh >= 0 || out.camera >= 0 || out.light >= 0) builder.addNode(std::move(out));
  }
}

}  // namespace holocast::anim
