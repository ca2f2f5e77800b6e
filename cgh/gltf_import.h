// glTF 2.0 import (.gltf, .glb) with tinygltf, with every accessor bounds-checked.
//
// Contract: returns a Scene whose nodes are the default scene's (or scene 0's; with no scenes,
// every root node's) node trees, parents first, world transforms evaluated in double. The
// container is told by its magic bytes ("glTF": binary), not by the file name.
//
// What is read, and checked: every mesh (triangle primitives; strips and fans become lists),
// every material, the baseColor texture of every material, every KHR_lights_punctual light,
// every camera, the nodes of the scene (with their rest TRS), and every animation (channels and
// samplers, keyframes bounds- and type-checked), skins (joints, inverse bind matrices) and
// morph targets (position and normal deltas, default weights). Meshes are imported in bind
// pose; the pose is applied by anim/ (deform.h, scene_posing.h). Unused images and nodes
// outside the scene are left to tinygltf's parse and not read. Buffers are loaded by holocast: one that cannot be had (a .gltf buffer without uri, a URL, a missing file) is
// an error only when something that is read lies in it. External files are resolved relative to
// the glTF file; URIs with a scheme (http:, file:) are refused.
//
// Errors: anything malformed throws holocast::Error(ErrorKind::Input) with one line naming the
// file and the field at fault, e.g.
//   "scene.gltf: meshes[0].primitives[1].indices: accessors[3]: elements exceed bufferViews[2]
//    (needs 96 bytes, has 64)"
// Missing, empty, non-JSON and truncated files, NaN or Inf in positions, normals, texcoords or
// transforms, and index values out of range are errors. An extension in extensionsRequired other
// than KHR_lights_punctual is refused (glTF 2.0 §3.12): "scene.gltf: extension 'EXT_foo' is
// required but not supported"; so is an asset whose version is not 2.x or whose minVersion is
// above 2.0.
//
// Textures: a baseColor texture whose image cannot be read or decoded (missing file, not PNG or
// JPEG, corrupt data) is an error naming the texture and the image: a hologram silently without
// its texture would be wrong. A texture without an image source (spec: left to an extension)
// leaves its materials untextured, with a warning. Images are decoded from sRGB with the exact
// EOTF into linear float RGB; 8- and 16-bit, grey, grey+alpha, RGB and RGBA are read; alpha is
// dropped.
//
// Warnings (Scene::warnings, one line each, no file name): unsupported but valid content that
// is kept out of the scene, e.g. "mesh 'Cube' primitive 1: mode LINES not supported, skipped",
// "light 'x': spot lights not supported, skipped", a primitive without POSITION, vertices left
// over from whole triangles, a missing TEXCOORD set, unknown extensionsUsed.
//
// Limits (so that no input exhausts memory or stack; beyond them, an error): files up to
// 2^31 - 1 bytes, each read once however many buffers name it; a texture up to 2^26 pixels and
// all of them 2^28; accessors without a bufferView up to 2^24 elements; 4 GiB of decoded vertex
// and index data in all (accessors may share bytes); JSON nested up to 256 deep.
// Thread safety: none shared; concurrent imports of different files are fine.
#pragma once

#include <string>
#include <vector>

#include "holocast/cgh/scene.h"

namespace holocast::cgh {

Scene importGltf(const std::string& path);

// The same from the file's bytes already in memory: `path` names the file in messages, and
// external URIs resolve relative to its directory (a directory that does not exist makes every
// external URI unavailable).
Scene importGltfFromMemory(std::vector<unsigned char> bytes, const std::string& path);

}  // namespace holocast::cgh
