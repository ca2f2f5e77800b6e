// Geometry the hologram cannot see (spec §1: objects are at z < 0 of the hologram frame).
// Rays leave the plane z = 0 toward −z and count hits at t > 0, so a triangle with all three
// vertices at z ≥ 0 (on or behind the plane) can never be hit: it is removed before the BVH is
// built, and counted (PREFIX.json: triangles_behind_plane). A triangle that crosses the plane
// stays; only its part at z < 0 can be hit. Hits nearer than one wavelength are dropped by the
// hologram pass itself (rays_near), so no 1/t singularity reaches the field.
#pragma once

#include <cstddef>

#include "holocast/cgh/scene_geometry.h"

namespace holocast::cgh {

// Removes triangles entirely at z >= 0, recomputes bounds; returns how many were removed.
size_t removeTrianglesBehindPlane(SceneGeometry& geometry);

}  // namespace holocast::cgh
