// Watertight ray/triangle intersection in double precision.
// Woop, Benthin, Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013.
//
// Contract: two-sided; returns a hit for t in (tMin, tMax). A ray that meets a closed mesh
// never passes between its triangles: the edge functions of a shared edge are computed from the
// same sheared vertices, and this file is compiled with -ffp-contract=off so that no FMA makes
// them differ. gpu/shaders/hologram.comp evaluates the same formulas in the same order (with
// `precise`), so both paths make the same hit decisions. ray_triangle.cpp writes down the exact
// order of operations that the GLSL twin must follow.
//
// Ill-conditioned cases (tests/test_watertight.cpp): a triangle with two coincident vertices has
// det == 0 exactly and is never hit. For a collinear (zero-area) triangle, or a ray that lies in
// the triangle's plane to within rounding, U, V, W are rounding noise: a hit may be reported,
// also for an in-plane ray that passes beside the triangle. Even then nothing is NaN, the weights
// are in [0, 1] and sum to 1, and t is a convex combination of the distances at which the ray
// crosses the vertices' planes of constant kz (cgh/bvh.h relies on this); only where t lies
// in that range is undetermined. Away from those cases a hit means that the line passes within a
// few ulps of the triangle, and t and the weights are accurate to a few ulps over the sine of the
// angle between ray and plane.
#pragma once

#include <glm/glm.hpp>

namespace holocast::cgh {

struct RayHit {
  double t = 0;                   // distance along the unit direction, metres
  double b0 = 0, b1 = 0, b2 = 0;  // barycentric weights of the triangle's vertices 0, 1, 2
};

// Per-ray constants of the watertight test (axis permutation and shear).
struct WatertightRay {
  glm::dvec3 origin;
  int kx = 0, ky = 1, kz = 2;
  double sx = 0, sy = 0, sz = 1;
};

WatertightRay prepareWatertightRay(const glm::dvec3& origin, const glm::dvec3& direction);

// direction: non-zero (unit in the engine: t is then a distance in metres).
// True when the ray hits the triangle (a, b, c) with tMin < t < tMax; fills hit (untouched on a
// miss). Pure; no allocation.
bool intersectWatertight(const WatertightRay& ray, const glm::dvec3& a, const glm::dvec3& b,
                         const glm::dvec3& c, double tMin, double tMax, RayHit& hit);

}  // namespace holocast::cgh
