// A posed scene written back as a static glTF (holocast scene --bake): the skin and morph
// deformation applied, so the file needs no animation runtime to show the pose.
#pragma once

#include "holocast/cgh/scene.h"
#include "holocast/cgh/scene_builder.h"

namespace holocast::anim {

// Bakes a posed scene (anim::poseScene) into a static one: every mesh instance becomes a mesh
// of its posed vertices (skinned ones in world space under an identity node; morphed ones in
// object space under a node with the instance's world matrix; rigid ones as they are, under that
// matrix), keeping each triangle's rest pose in _REST_POSITION; cameras and lights become nodes
// with their world matrices. Materials keep their base colour and emission (textures are not
// baked: Error(Usage) for a scene that uses one). No animations, skins or morph targets remain, and
// importing the file gives the same triangles, frame, lights and phase field.
void bakePose(const cgh::Scene& posed, cgh::GltfBuilder& builder);

}  // namespace holocast::anim
