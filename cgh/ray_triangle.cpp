// Watertight ray/triangle intersection in double precision.
// Woop, Benthin, Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013, Listing 1,
// made two-sided and without the paper's "fall back to double" step (this is already double).
//
// Why it is watertight: every vertex is translated and sheared by the same per-ray constants, so a
// vertex shared by two triangles has bit-identical sheared coordinates in both. All three edge
// functions have the one form  E(P, Q) = Qx*Py - Qy*Px  (U = E(B, C), V = E(C, A), W = E(A, B)),
// so the edge that two triangles share is evaluated from the same two products in both, and
// fl(p - q) == -fl(q - p): the two triangles see exactly opposite values. The sheared (rounded)
// vertices form a closed mesh of their own; the sign of fl(p) - fl(q) is the sign of
// fl(p) - fl(q) computed exactly, and rounding is monotone, so a rounded edge function can turn
// the exact sign into zero but never into the opposite sign. Hence the triangle of that mesh
// which covers the ray is accepted, and E == 0 (a ray through an edge or a vertex) is accepted by
// every neighbour that has it. The one remaining hole is det == 0 with a non-degenerate triangle
// (all three products round equal: sub-ulp triangles), where the paper would need more precision.
//
// Evaluation order. gpu/shaders/hologram.comp has a GLSL twin that must make identical
// decisions; both are compiled without FMA contraction (-ffp-contract=off here, `precise`
// there). Every line below is one rounded IEEE double operation per arithmetic operator, in
// exactly this order (left to right where a line has several):
//
//   prepare (per ray, direction d):
//     kz = (|dx| > |dy|) ? ((|dx| > |dz|) ? 0 : 2) : ((|dy| > |dz|) ? 1 : 2)
//          (ties go to the later axis)
//     kx = (kz + 1) % 3;  ky = (kx + 1) % 3;  if (d[kz] < 0) swap(kx, ky)   (keeps the winding)
//     sx = d[kx] / d[kz];  sy = d[ky] / d[kz];  sz = 1 / d[kz]
//   per triangle (a, b, c), origin o:
//     A = a - o;  B = b - o;  C = c - o                       (componentwise)
//     Ax = A[kx] - sx*A[kz];  Ay = A[ky] - sy*A[kz]          (the product first, then subtract)
//     Bx = B[kx] - sx*B[kz];  By = B[ky] - sy*B[kz]
//     Cx = C[kx] - sx*C[kz];  Cy = C[ky] - sy*C[kz]
//     U = Cx*By - Cy*Bx                                      (weight of a)
//     V = Ax*Cy - Ay*Cx                                      (weight of b)
//     W = Bx*Ay - By*Ax                                      (weight of c)
//     reject if (U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0)   (two-sided)
//     det = (U + V) + W;               reject if det == 0
//     Az = sz*A[kz];  Bz = sz*B[kz];  Cz = sz*C[kz]
//     T = (U*Az + V*Bz) + W*Cz
//     t = T / det;                     accept iff tMin < t && t < tMax   (NaN fails)
//     b0 = U / det;  b1 = V / det;  b2 = W / det
//
// The decisions use three divisions: sx, sy (per ray: they enter every sheared coordinate) and
// t = T / det (the range check). So both sides decide alike only if their double divisions are
// correctly rounded, as IEEE 754 (and x86-64) are; a GPU whose fp64 division is not would still
// be watertight (each ray is consistent with itself), just not bit-identical to this file.
// Watertightness itself rests on the subtractions and products, which must round as written.
#include "holocast/cgh/ray_triangle.h"

#include <cmath>
#include <utility>

namespace holocast::cgh {

WatertightRay prepareWatertightRay(const glm::dvec3& origin, const glm::dvec3& direction) {
  WatertightRay ray;
  ray.origin = origin;
  const double ax = std::abs(direction.x), ay = std::abs(direction.y), az = std::abs(direction.z);
  ray.kz = (ax > ay) ? ((ax > az) ? 0 : 2) : ((ay > az) ? 1 : 2);
  ray.kx = (ray.kz + 1) % 3;
  ray.ky = (ray.kx + 1) % 3;
  if (direction[ray.kz] < 0.0) std::swap(ray.kx, ray.ky);
  ray.sx = direction[ray.kx] / direction[ray.kz];
  ray.sy = direction[ray.ky] / direction[ray.kz];
  ray.sz = 1.0 / direction[ray.kz];
  return ray;
}

bool intersectWatertight(const WatertightRay& ray, const glm::dvec3& a, const glm::dvec3& b,
                         const glm::dvec3& c, double tMin, double tMax, RayHit& hit) {
  const glm::dvec3 A = a - ray.origin;
  const glm::dvec3 B = b - ray.origin;
  const glm::dvec3 C = c - ray.origin;

  const double Ax = A[ray.kx] - ray.sx * A[ray.kz];
  const double Ay = A[ray.ky] - ray.sy * A[ray.kz];
  const double Bx = B[ray.kx] - ray.sx * B[ray.kz];
  const double By = B[ray.ky] - ray.sy * B[ray.kz];
  const double Cx = C[ray.kx] - ray.sx * C[ray.kz];
  const double Cy = C[ray.ky] - ray.sy * C[ray.kz];

  const double U = Cx * By - Cy * Bx;
  const double V = Ax * Cy - Ay * Cx;
  const double W = Bx * Ay - By * Ax;

  // Two-sided: the origin must be on the same side of all three edges (zero counts as either).
  if ((U < 0.0 || V < 0.0 || W < 0.0) && (U > 0.0 || V > 0.0 || W > 0.0)) return false;

  const double det = U + V + W;  // (U + V) + W
  if (det == 0.0)
    return false;  // degenerate in projection: the ray lies in the plane, or zero area

  const double Az = ray.sz * A[ray.kz];
  const double Bz = ray.sz * B[ray.kz];
  const double Cz = ray.sz * C[ray.kz];
  const double T = U * Az + V * Bz + W * Cz;  // (U*Az + V*Bz) + W*Cz

  const double t = T / det;
  if (!(t > tMin && t < tMax)) return false;

  hit.t = t;
  hit.b0 = U / det;
  hit.b1 = V / det;
  hit.b2 = W / det;
  return true;
}

}  // namespace holocast::cgh
