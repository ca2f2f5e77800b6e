// What both hologram kernels share (gpu/shaders/hologram.comp: per ray; hologram_coherent.comp:
// direction-coherent): bindings, the phase lattice, cis, the watertight double ray/triangle test
// of cgh/ray_triangle.cpp, the box test, shading and a ray's contribution (spec §3–§5), and
// the culling windows. Included after `#version`, the extensions and gpu/shared_types.h.
// Precision: docs/precision.md.
// Two variants from this one source: HOLOCAST_FP64 = 1 (the default: double, as the reference)
// and HOLOCAST_FP64 = 0 (devices without shaderFloat64: every double of the exact path is a
// float-float pair, gpu/shaders/float_float.glsl). Each function that touches a double has its
// two forms side by side under #if HOLOCAST_FP64, the double one exactly as it was.
#ifndef HOLOCAST_HOLOGRAM_COMMON_GLSL
#define HOLOCAST_HOLOGRAM_COMMON_GLSL

// Variants: a scene pays only for what it uses.
layout(constant_id = 0) const bool kTextures = true;      // any material has a texture
layout(constant_id = 1) const bool kPointLights = true;   // any light is a point light
layout(constant_id = 2) const bool kPhaseLattice = true;  // false: --phase-field zero
layout(constant_id = 3) const bool kVertexNormals = true; // any triangle has vertex normals
layout(constant_id = 4) const bool kRayDump = false;      // record every ray of one column
layout(constant_id = 5) const bool kCellSource = false;   // spec §5b --source cell
layout(constant_id = 6) const bool kSpotLights = true;    // any light is a spot light
layout(constant_id = 7) const bool kEmission = true;      // any material emits (spec §3)

layout(std140, set = 0, binding = 0) uniform ParamsBlock { HologramParams P; };
layout(std430, set = 0, binding = 1) readonly buffer NodesBlock { BvhNode nodes[]; };
#if HOLOCAST_FP64
layout(std430, set = 0, binding = 2) readonly buffer PositionsBlock { double positions[]; };
#else
layout(std430, set = 0, binding = 2) readonly buffer PositionsBlock { vec2 positions[]; };
// The positions and sines as the reference's doubles (bit patterns), read only by the exact
// phase-cell fallback (restCellIndex); exactSines[fanN] is the pitch, [fanN + 1] the cell.
layout(std430, set = 0, binding = 11) readonly buffer ExactPositionsBlock { uvec2 exactPositions[]; };
layout(std430, set = 0, binding = 12) readonly buffer ExactSinesBlock { uvec2 exactSines[]; };
#endif
layout(std430, set = 0, binding = 3) readonly buffer ShadingBlock { TriangleShading shading[]; };
layout(std430, set = 0, binding = 4) readonly buffer MaterialsBlock { MaterialGpu materials[]; };
layout(std430, set = 0, binding = 5) readonly buffer TexelsBlock { float texels[]; };
layout(std430, set = 0, binding = 6) readonly buffer LightsBlock { LightGpu lights[]; };
#if HOLOCAST_FP64
layout(std430, set = 0, binding = 7) readonly buffer SinesBlock { double sines[]; };
#else
layout(std430, set = 0, binding = 7) readonly buffer SinesBlock { vec2 sines[]; };
#endif
layout(std430, set = 0, binding = 8) buffer AccumBlock { SampleAccum samples[]; };

layout(std430, set = 0, binding = 9) writeonly buffer DumpBlock { RayRecord dump[]; };
layout(std430, set = 0, binding = 10) readonly buffer NormalsBlock {
  TriangleNormals triNormals[];
};

layout(push_constant) uniform TileBlock { TilePush tile; };

#if !HOLOCAST_FP64
#include "gpu/shaders/float_float.glsl"
#include "gpu/shaders/soft_double.glsl"
#endif

const float kPi = 3.14159265358979;

// ---- spec §5: the phase lattice (cgh/phase_field.h, same constants) ------------------------
uint lowbias32(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

// (cos, sin) of q·π/2 + r for r in [−π/4, π/4] and the quadrant q (0..4; 4 is 0): float Taylor
// polynomials to ~1e-7. The callers reduce the cycle count exactly first, in their precision.
vec2 cisQuadrant(float r, float q) {
  float r2 = r * r;
  float s = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362880.0)))));
  float c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0 - r2 / 3628800.0))));
  int quadrant = int(q) & 3;
  if (quadrant == 0) return vec2(c, s);
  if (quadrant == 1) return vec2(-s, c);
  if (quadrant == 2) return vec2(-c, -s);
  return vec2(s, -c);
}

#if HOLOCAST_FP64
uint phaseCellIndex(double p, double cell) {
  double c = floor(p / cell);
  if (!(c > -2147483648.0lf)) c = -2147483648.0lf;
  if (c > 2147483647.0lf) c = 2147483647.0lf;
  return uint(int(c));
}

double phaseCycles(uint phaseId, dvec3 rest) {
  uint h = lowbias32(P.seed ^ 0x9e3779b9u);
  h = lowbias32(h ^ phaseId);
  h = lowbias32(h ^ phaseCellIndex(rest.x, P.phaseCell));
  h = lowbias32(h ^ phaseCellIndex(rest.y, P.phaseCell));
  h = lowbias32(h ^ phaseCellIndex(rest.z, P.phaseCell));
  return double(h >> 8) * (1.0lf / 16777216.0lf);
}

// (cos 2πx, sin 2πx) to ~1e-7, independent of the driver's sin/cos (Vulkan only promises
// 2^-11 absolute for those). The argument is reduced exactly in double first.
vec2 cisCycles(double cycles) {
  double f = cycles - floor(cycles);  // [0, 1)
  double y = f * 4.0lf;
  double q = floor(y + 0.5lf);        // quadrant 0..4
  float r = float((y - q) * 1.5707963267948966lf);  // [-π/4, π/4]
  return cisQuadrant(r, float(q));
}
#else
// floor of a float-float pair that is an integer, both halves integers, as int clamped like the
// reference's double: int(hi) + int(lo) is exact; near ±2^31 the halves are combined in wrapping
// unsigned arithmetic.
uint ffCellIndex(vec2 c) {
  if (!(c.x > -2147483648.0)) return c.y > 0.0 ? 0x80000000u + uint(int(c.y)) : 0x80000000u;
  if (c.x >= 2147483648.0) return c.y < 0.0 ? 0x80000000u + uint(int(c.y)) : 0x7FFFFFFFu;
  return uint(int(c.x) + int(c.y));
}

// The ray that contribution() is evaluating, for the exact fallback below (set by main).
uint gSampleI = 0u, gSampleJ = 0u, gRayM = 0u, gRayN = 0u;
uint gExactCells = 0u;  // phase-cell decisions taken by the fallback (added to exactFallbacks)
uint gExactSteps = 0u;  // its interpreter steps (loop iterations the per-ray kernel charges)

// The fallback's program: step k computes register 25 + k = op(register a, register b).
const int kExactBase = 25;
uint gOp[64];
int gA[64], gB[64];
int gSteps = 0;
int emit(uint op, int a, int b) {
  gOp[gSteps] = op;
  gA[gSteps] = a;
  gB[gSteps] = b;
  return kExactBase + gSteps++;
}

// The reference's cells floor(rest / cell) of the current ray's hit on triangle `tri`, from the
// reference's own double operations (cgh/ray_triangle.cpp and hologram_cpu.cpp, in their
// order) on the doubles the host gave, emulated in integers (soft_double.glsl). The operations
// run as a small program through one loop, so each is inlined once. False if a value left the
// normal range (the caller then keeps the float-float cells).
bool exactCells(uint tri, TriangleShading s, out uvec3 cells) {
  sdOk = true;
  uvec2 reg[kExactBase + 64];
  reg[0] = uvec2(0u, 0x3FF00000u);  // 1
  reg[1] = exactSines[P.fanN];      // pitch
  reg[2] = exactSines[P.fanN + 1u];  // cell
  // (i − (W−1)/2) and ((H−1)/2 − j) are exact in float, hence exact as doubles.
  reg[3] = sdFromFloat(float(gSampleI) - 0.5 * float(P.width - 1u));
  reg[4] = sdFromFloat(0.5 * float(P.height - 1u) - float(gSampleJ));
  reg[5] = exactSines[gRayM];
  reg[6] = exactSines[gRayN];
  for (int k = 0; k < 9; ++k) reg[7 + k] = exactPositions[9u * tri + uint(k)];
  const float rest[9] = float[9](s.r0x, s.r0y, s.r0z, s.r1x, s.r1y, s.r1z, s.r2x, s.r2y, s.r2z);
  for (int k = 0; k < 9; ++k) reg[16 + k] = sdFromFloat(rest[k]);
  gSteps = 0;
  const int ox = emit(kSdMul, 3, 1), oy = emit(kSdMul, 4, 1);
  // d = (sx, sy, −√((1 − sx²) − sy²)); the ray's axes follow from it (step 6), so the rest of
  // the program is emitted there.
  const int dz = emit(kSdNegSqrt, emit(kSdSub, emit(kSdSub, 0, emit(kSdMul, 5, 5)), emit(kSdMul, 6, 6)), 0);
  int q[3];
  for (int k = 0; k < gSteps; ++k) {
    reg[kExactBase + k] = sdApply(gOp[k], reg[gA[k]], reg[gB[k]]);
    if (kExactBase + k != dz) continue;
    const int d[3] = int[3](5, 6, dz), o[3] = int[3](ox, oy, -1);
    int kz = sdAbsLess(reg[6], reg[5]) ? (sdAbsLess(reg[dz], reg[5]) ? 0 : 2)
                                       : (sdAbsLess(reg[dz], reg[6]) ? 1 : 2);
    int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
    if (sdNegative(reg[d[kz]])) {
      int swap = kx;
      kx = ky;
      ky = swap;
    }
    const int sx = emit(kSdDiv, d[kx], d[kz]), sy = emit(kSdDiv, d[ky], d[kz]);
    int X[3], Y[3];
    for (int w = 0; w < 3; ++w) {
      int v[3];
      for (int c = 0; c < 3; ++c)  // v − o; o.z = 0 leaves z as it is (x − 0 = x exactly)
        v[c] = o[c] < 0 ? 7 + 3 * w + c : emit(kSdSub, 7 + 3 * w + c, o[c]);
      X[w] = emit(kSdSub, v[kx], emit(kSdMul, sx, v[kz]));
      Y[w] = emit(kSdSub, v[ky], emit(kSdMul, sy, v[kz]));
    }
    const int U = emit(kSdSub, emit(kSdMul, X[2], Y[1]), emit(kSdMul, Y[2], X[1]));
    const int V = emit(kSdSub, emit(kSdMul, X[0], Y[2]), emit(kSdMul, Y[0], X[2]));
    const int W = emit(kSdSub, emit(kSdMul, X[1], Y[0]), emit(kSdMul, Y[1], X[0]));
    const int det = emit(kSdAdd, emit(kSdAdd, U, V), W);
    const int b0 = emit(kSdDiv, U, det), b1 = emit(kSdDiv, V, det), b2 = emit(kSdDiv, W, det);
    for (int c = 0; c < 3; ++c)
      q[c] = emit(kSdDiv, emit(kSdAdd, emit(kSdAdd, emit(kSdMul, b0, 16 + c), emit(kSdMul, b1, 19 + c)),
                               emit(kSdMul, b2, 22 + c)),
                  2);
  }
  gExactSteps += uint(gSteps);
  cells = uvec3(sdFloorIndex(reg[q[0]]), sdFloorIndex(reg[q[1]]), sdFloorIndex(reg[q[2]]));
  return sdOk;
}

// floor(rest / cell) per axis as the reference decides it. The float-float quotient carries ~46
// good bits; it settles the cell unless it lies within 2^-30 (relative, and absolute below 1)
// of a cell wall, where the reference's own 53-bit rounding decides. For generic rays that has
// a probability of ~10^-9 per axis, but every ray of a structured family can land there when
// geometry lies on the walls: the fan's central ray sx = 0 from samples at multiples of the
// cell (cell = pitch in the hit model) onto an object placed at a multiple of a half pitch, or a
// face in a plane x = k·cell. Those rays take the reference's arithmetic (exactCells), so their
// cells, and the phase-lattice term, are the reference's. An axis on which all three rest
// vertices are 0 (a face in a coordinate plane) is certain: the reference's b·r is ±0 there.
uvec3 restCells(uint tri, TriangleShading s, mat3x2 rest) {
  uvec3 cells;
  bool doubt = false;
  const bvec3 flatZero = bvec3(s.r0x == 0.0 && s.r1x == 0.0 && s.r2x == 0.0,
                               s.r0y == 0.0 && s.r1y == 0.0 && s.r2y == 0.0,
                               s.r0z == 0.0 && s.r1z == 0.0 && s.r2z == 0.0);
  for (int k = 0; k < 3; ++k) {
    const vec2 x = ffDiv(rest[k], P.phaseCell);
    cells[k] = flatZero[k] ? 0u : ffCellIndex(ffFloor(x));
    const vec2 nearest = ffFloor(ffAddFloat(x, 0.5));
    if (!flatZero[k] && abs(ffSub(x, nearest).x) <= 9.3132257e-10 * max(1.0, abs(x.x))) doubt = true;
  }
  if (doubt) {
    uvec3 exact;
    if (exactCells(tri, s, exact)) {
      cells = exact;
      ++gExactCells;
    }
  }
  return cells;
}

// φ/2π in cycles: 24 bits over 2^24, exact in a float.
float phaseCycles(uint phaseId, uvec3 cells) {
  uint h = lowbias32(P.seed ^ 0x9e3779b9u);
  h = lowbias32(h ^ phaseId);
  h = lowbias32(h ^ cells.x);
  h = lowbias32(h ^ cells.y);
  h = lowbias32(h ^ cells.z);
  return float(h >> 8) * (1.0 / 16777216.0);
}

// (cos 2πx, sin 2πx) as in the double variant: the fraction of a cycle and the quadrant are
// taken in float-float (error ≈ 2^-48 of the cycle count), then the float polynomials.
vec2 cisCycles(vec2 cycles) {
  vec2 f = ffSub(cycles, ffFloor(cycles));  // [0, 1)
  vec2 y = f * 4.0;                          // exact: a power of two
  float q = ffFloor(ffAddFloat(y, 0.5)).x;   // quadrant 0..4
  float r = (ffAddFloat(y, -q).x) * 1.5707963267948966;  // [-π/4, π/4]
  return cisQuadrant(r, q);
}
#endif

#if HOLOCAST_FP64
// ---- Watertight ray/triangle test (cgh/ray_triangle.cpp, same order of operations) ---------
struct Ray {
  dvec3 origin;
  int kx, ky, kz;
  double sx, sy, sz;
};

Ray prepareRay(dvec3 origin, dvec3 d) {
  Ray ray;
  ray.origin = origin;
  dvec3 a = abs(d);
  ray.kz = (a.x > a.y) ? ((a.x > a.z) ? 0 : 2) : ((a.y > a.z) ? 1 : 2);
  ray.kx = (ray.kz + 1) % 3;
  ray.ky = (ray.kx + 1) % 3;
  if (d[ray.kz] < 0.0lf) {
    int swap = ray.kx;
    ray.kx = ray.ky;
    ray.ky = swap;
  }
  ray.sx = d[ray.kx] / d[ray.kz];
  ray.sy = d[ray.ky] / d[ray.kz];
  ray.sz = 1.0lf / d[ray.kz];
  return ray;
}

dvec3 vertex(uint tri, int v) {
  uint base = tri * 9u + uint(v) * 3u;
  return dvec3(positions[base], positions[base + 1u], positions[base + 2u]);
}

// Returns true and sets t, b (barycentrics) when tMin < t < tMax.
bool intersectTriangle(Ray ray, uint tri, double tMin, double tMax, out double t, out dvec3 b) {
  precise dvec3 A = vertex(tri, 0) - ray.origin;
  precise dvec3 B = vertex(tri, 1) - ray.origin;
  precise dvec3 C = vertex(tri, 2) - ray.origin;
  precise double Ax = A[ray.kx] - ray.sx * A[ray.kz];
  precise double Ay = A[ray.ky] - ray.sy * A[ray.kz];
  precise double Bx = B[ray.kx] - ray.sx * B[ray.kz];
  precise double By = B[ray.ky] - ray.sy * B[ray.kz];
  precise double Cx = C[ray.kx] - ray.sx * C[ray.kz];
  precise double Cy = C[ray.ky] - ray.sy * C[ray.kz];
  precise double U = Cx * By - Cy * Bx;
  precise double V = Ax * Cy - Ay * Cx;
  precise double W = Bx * Ay - By * Ax;
  t = 0.0lf;
  b = dvec3(0.0lf);
  if ((U < 0.0lf || V < 0.0lf || W < 0.0lf) && (U > 0.0lf || V > 0.0lf || W > 0.0lf)) return false;
  precise double det = U + V + W;
  if (det == 0.0lf) return false;
  precise double Az = ray.sz * A[ray.kz];
  precise double Bz = ray.sz * B[ray.kz];
  precise double Cz = ray.sz * C[ray.kz];
  precise double T = U * Az + V * Bz + W * Cz;
  precise double tt = T / det;
  if (!(tt > tMin && tt < tMax)) return false;
  t = tt;
  b = dvec3(U / det, V / det, W / det);
  return true;
}
#else
// The watertight test in float-float: the reference's formulas in the reference's order, each
// operation carrying 48 bits instead of 53. Watertightness survives: an edge shared by two
// triangles gets its edge function from the same sheared vertex coordinates in the opposite
// order, and float-float products commute and sums negate exactly (both error-free
// transformations are symmetric), so the two triangles see exactly opposite signs.
struct Ray {
  mat3x2 origin;
  int kx, ky, kz;
  vec2 sx, sy, sz;
};

Ray prepareRay(mat3x2 origin, mat3x2 d) {
  Ray ray;
  ray.origin = origin;
  vec2 ax = ffAbs(d[0]), ay = ffAbs(d[1]), az = ffAbs(d[2]);
  ray.kz = ffLess(ay, ax) ? (ffLess(az, ax) ? 0 : 2) : (ffLess(az, ay) ? 1 : 2);
  ray.kx = (ray.kz + 1) % 3;
  ray.ky = (ray.kx + 1) % 3;
  if (d[ray.kz].x < 0.0) {
    int swap = ray.kx;
    ray.kx = ray.ky;
    ray.ky = swap;
  }
  ray.sx = ffDiv(d[ray.kx], d[ray.kz]);
  ray.sy = ffDiv(d[ray.ky], d[ray.kz]);
  ray.sz = ffDiv(vec2(1.0, 0.0), d[ray.kz]);
  return ray;
}

mat3x2 vertex(uint tri, int v) {
  uint base = tri * 9u + uint(v) * 3u;
  return mat3x2(positions[base], positions[base + 1u], positions[base + 2u]);
}

// Returns true and sets t, b (barycentrics) when tMin < t < tMax.
bool intersectTriangle(Ray ray, uint tri, vec2 tMin, vec2 tMax, out vec2 t, out mat3x2 b) {
  mat3x2 A = ff3Sub(vertex(tri, 0), ray.origin);
  mat3x2 B = ff3Sub(vertex(tri, 1), ray.origin);
  mat3x2 C = ff3Sub(vertex(tri, 2), ray.origin);
  vec2 Ax = ffSub(A[ray.kx], ffMul(ray.sx, A[ray.kz]));
  vec2 Ay = ffSub(A[ray.ky], ffMul(ray.sy, A[ray.kz]));
  vec2 Bx = ffSub(B[ray.kx], ffMul(ray.sx, B[ray.kz]));
  vec2 By = ffSub(B[ray.ky], ffMul(ray.sy, B[ray.kz]));
  vec2 Cx = ffSub(C[ray.kx], ffMul(ray.sx, C[ray.kz]));
  vec2 Cy = ffSub(C[ray.ky], ffMul(ray.sy, C[ray.kz]));
  vec2 U = ffSub(ffMul(Cx, By), ffMul(Cy, Bx));
  vec2 V = ffSub(ffMul(Ax, Cy), ffMul(Ay, Cx));
  vec2 W = ffSub(ffMul(Bx, Ay), ffMul(By, Ax));
  t = vec2(0.0);
  b = mat3x2(0.0);
  // Normalized pairs: the sign of the value is the sign of hi.
  if ((U.x < 0.0 || V.x < 0.0 || W.x < 0.0) && (U.x > 0.0 || V.x > 0.0 || W.x > 0.0)) return false;
  vec2 det = ffAdd(ffAdd(U, V), W);
  if (det.x == 0.0) return false;
  vec2 Az = ffMul(ray.sz, A[ray.kz]);
  vec2 Bz = ffMul(ray.sz, B[ray.kz]);
  vec2 Cz = ffMul(ray.sz, C[ray.kz]);
  vec2 T = ffAdd(ffAdd(ffMul(U, Az), ffMul(V, Bz)), ffMul(W, Cz));
  vec2 tt = ffDiv(T, det);
  if (!(ffLess(tMin, tt) && ffLess(tt, tMax))) return false;
  t = tt;
  b = mat3x2(ffDiv(U, det), ffDiv(V, det), ffDiv(W, det));
  return true;
}
#endif

// ---- Float slab test against a padded node box (cgh/bvh.cpp hitBox, same rule) ----------
// The ray's line must meet the box (any t), and the box's slab along the watertight test's kz
// axis must meet [tMin, tMax]: a degenerate triangle's t can lie anywhere within its kz slab,
// so clipping the usual three-slab interval could skip a triangle the reference keeps.
// Offsets box − origin are formed in double and rounded once; intervals are widened by 2^-21.
float widenTowardPlus(float t) { return t * (t >= 0.0 ? 1.000000476837158 : 0.999999523162842); }
float widenTowardMinus(float t) { return t * (t >= 0.0 ? 0.999999523162842 : 1.000000476837158); }

#if HOLOCAST_FP64
bool hitBox(BvhNode n, dvec3 o, vec3 inv, int kz, double tMin, double tMax) {
  vec3 lo = vec3(dvec3(n.minX, n.minY, n.minZ) - o);
  vec3 hi = vec3(dvec3(n.maxX, n.maxY, n.maxZ) - o);
  vec3 t0 = lo * inv, t1 = hi * inv;
  vec3 tNear = min(t0, t1), tFar = max(t0, t1);
  float lineEnter = widenTowardMinus(max(max(tNear.x, tNear.y), tNear.z));
  float lineLeave = widenTowardPlus(min(min(tFar.x, tFar.y), tFar.z));
  float enter = widenTowardMinus(tNear[kz]);
  float leave = widenTowardPlus(tFar[kz]);
  return lineEnter <= lineLeave && double(enter) <= tMax && double(leave) >= tMin;
}
#else
bool hitBox(BvhNode n, mat3x2 o, vec3 inv, int kz, vec2 tMin, vec2 tMax) {
  vec3 lo = vec3(ffSub(ffFromFloat(n.minX), o[0]).x, ffSub(ffFromFloat(n.minY), o[1]).x,
                 ffSub(ffFromFloat(n.minZ), o[2]).x);
  vec3 hi = vec3(ffSub(ffFromFloat(n.maxX), o[0]).x, ffSub(ffFromFloat(n.maxY), o[1]).x,
                 ffSub(ffFromFloat(n.maxZ), o[2]).x);
  vec3 t0 = lo * inv, t1 = hi * inv;
  vec3 tNear = min(t0, t1), tFar = max(t0, t1);
  float lineEnter = widenTowardMinus(max(max(tNear.x, tNear.y), tNear.z));
  float lineLeave = widenTowardPlus(min(min(tFar.x, tFar.y), tFar.z));
  float enter = widenTowardMinus(tNear[kz]);
  float leave = widenTowardPlus(tFar[kz]);
  return lineEnter <= lineLeave && floatLessEqualFF(enter, tMax) && floatGreaterEqualFF(leave, tMin);
}
#endif

// ---- Texture and shading (spec §3) ----------------------------------------------------------
int wrapIndex(int i, int size, uint mode) {
  if (mode == 1u) return clamp(i, 0, size - 1);
  if (mode == 2u) {
    int period = 2 * size;
    int k = ((i % period) + period) % period;
    return k < size ? k : period - 1 - k;
  }
  return ((i % size) + size) % size;
}

float texelAt(MaterialGpu m, int x, int y) {
  return texels[m.texelOffset + uint(y) * m.width + uint(x)];
}

float materialLuminance(uint material, vec2 uv) {
  MaterialGpu m = materials[material];
  if (!kTextures || m.texelOffset == HC_NO_TEXTURE) return m.luminance;
  int w = int(m.width), h = int(m.height);
  if (m.nearest != 0u) {
    int x = int(floor(clamp(uv.x * float(w), -1e9, 1e9)));
    int y = int(floor(clamp(uv.y * float(h), -1e9, 1e9)));
    return texelAt(m, wrapIndex(x, w, m.wrapS), wrapIndex(y, h, m.wrapT));
  }
  float fx = clamp(uv.x * float(w) - 0.5, -1e9, 1e9);
  float fy = clamp(uv.y * float(h) - 0.5, -1e9, 1e9);
  float x0 = floor(fx), y0 = floor(fy);
  float ax = fx - x0, ay = fy - y0;
  int xa = wrapIndex(int(x0), w, m.wrapS), xb = wrapIndex(int(x0) + 1, w, m.wrapS);
  int ya = wrapIndex(int(y0), h, m.wrapT), yb = wrapIndex(int(y0) + 1, h, m.wrapT);
  return (1.0 - ay) * ((1.0 - ax) * texelAt(m, xa, ya) + ax * texelAt(m, xb, ya)) +
         ay * ((1.0 - ax) * texelAt(m, xa, yb) + ax * texelAt(m, xb, yb));
}

// spec §3's amplitude sqrt(ρ·(ka·ambient + kd·Σ lights) + E) at the point source (float: amplitude
// errors add linearly, ~1e-7), for both precisions: `normal` is the interpolated vertex normal
// or the face's (any length; zero turns it into −view), turned toward −fd (the view).
float shadedAmplitude(TriangleNormals tn, TriangleShading s, vec3 fb, vec3 normal, vec3 fd,
                      vec3 point) {
  float len = length(normal);
  normal = len > 0.0 ? normal / len : -fd;
  if (dot(normal, fd) > 0.0) normal = -normal;

  vec2 uv = vec2(0.0);
  if (kTextures && (tn.flags & 2u) != 0u)
    uv = fb.x * vec2(s.u0, s.v0) + fb.y * vec2(s.u1, s.v1) + fb.z * vec2(s.u2, s.v2);
  float rho = materialLuminance(s.material, uv);

  float direct = 0.0;
  for (uint l = 0u; l < P.lightCount; ++l) {
    LightGpu light = lights[l];
    vec3 v = vec3(light.x, light.y, light.z);
    if ((kPointLights && light.type == 1u) || (kSpotLights && light.type == 2u)) {
      vec3 toLight = v - point;
      float distance = length(toLight);
      if (distance == 0.0 || (light.range > 0.0 && distance > light.range)) continue;
      vec3 unit = toLight / distance;
      float received = light.intensity / (distance * distance);
      if (kSpotLights && light.type == 2u) {
        // The cone factor of spec §3 as ((1 − cos θo) − (1 − cd))·a, with 1 − cd from the part
        // of the light-to-point vector across the axis: cd − cos θo itself would cancel in float
        // and lose a·10⁻⁷ (docs/precision.md). A point behind the spot (cd ≤ 0) is dark.
        vec3 axis = vec3(light.dx, light.dy, light.dz);
        float along = -dot(axis, toLight);
        float cone = 0.0;
        if (along > 0.0) {
          vec3 across = -toLight - along * axis;
          float oneMinusCd = dot(across, across) / (distance * (distance + along));
          cone = clamp((light.coneOuter - oneMinusCd) * light.coneScale, 0.0, 1.0);
        }
        received *= cone * cone;
      }
      direct += received * max(dot(unit, normal), 0.0);
    } else if (light.type == 0u) {
      direct += light.intensity * max(dot(v, normal), 0.0);
    }
  }
  float intensity = rho * (P.ka * P.ambient + P.kd * direct);
  if (kEmission) intensity += materials[s.material].emission;
  float amplitude = sqrt(max(intensity, 0.0));
  return amplitude;
}

#if HOLOCAST_FP64
// spec §5b --source cell: the centre of the lattice cell that the ray hit (rest pose), projected
// onto the rest triangle's plane as weights w of its vertices; the same weights of the current
// vertices place the point source. Same formulas and order as cgh/hologram_cpu.cpp
// sourcePoint(). A rest triangle of (almost) no area keeps the hit's barycentrics.
dvec3 cellWeights(TriangleShading s, dvec3 rest, dvec3 b) {
  double cell = P.phaseCell;
  dvec3 centre = dvec3((double(int(phaseCellIndex(rest.x, cell))) + 0.5lf) * cell,
                       (double(int(phaseCellIndex(rest.y, cell))) + 0.5lf) * cell,
                       (double(int(phaseCellIndex(rest.z, cell))) + 0.5lf) * cell);
  dvec3 r0 = dvec3(s.r0x, s.r0y, s.r0z), r1 = dvec3(s.r1x, s.r1y, s.r1z), r2 = dvec3(s.r2x, s.r2y, s.r2z);
  precise dvec3 e1 = r1 - r0, e2 = r2 - r0, w = centre - r0;
  precise double d11 = e1.x * e1.x + e1.y * e1.y + e1.z * e1.z;
  precise double d12 = e1.x * e2.x + e1.y * e2.y + e1.z * e2.z;
  precise double d22 = e2.x * e2.x + e2.y * e2.y + e2.z * e2.z;
  precise double den = d11 * d22 - d12 * d12;
  if (!(den > 1e-12lf * d11 * d22)) return b;
  precise double w1 = w.x * e1.x + w.y * e1.y + w.z * e1.z;
  precise double w2 = w.x * e2.x + w.y * e2.y + w.z * e2.z;
  precise double beta1 = (d22 * w1 - d12 * w2) / den;
  precise double beta2 = (d11 * w2 - d12 * w1) / den;
  return dvec3(1.0lf - beta1 - beta2, beta1, beta2);
}

// The contribution of one ray that hit triangle `tri` at distance t with barycentrics b. Returns
// false (and no wave) when the point source lies within a wavelength of the sample.
bool contribution(uint tri, dvec3 origin, dvec3 d, double t, dvec3 b, out dvec2 wave,
                  out double cyclesOut) {
  TriangleShading s = shading[tri];
  TriangleNormals tn = triNormals[tri];
  dvec3 rest = dvec3(0.0lf);
  if (kPhaseLattice || kCellSource)
    rest = b.x * dvec3(s.r0x, s.r0y, s.r0z) + b.y * dvec3(s.r1x, s.r1y, s.r1z) +
           b.z * dvec3(s.r2x, s.r2y, s.r2z);
  dvec3 w = b;
  dvec3 source = origin + t * d;
  double r = t;
  vec3 fd = vec3(d);
  if (kCellSource) {
    w = cellWeights(s, rest, b);
    source = w.x * vertex(tri, 0) + w.y * vertex(tri, 1) + w.z * vertex(tri, 2);
    dvec3 toPoint = source - origin;
    r = sqrt(toPoint.x * toPoint.x + toPoint.y * toPoint.y + toPoint.z * toPoint.z);
    if (r > 0.0lf) fd = vec3(toPoint / r);
    cyclesOut = 0.0lf;
    wave = dvec2(0.0lf);
    if (r < P.nearLimit) return false;
  }
  vec3 fb = vec3(w);
  vec3 normal = vec3(0.0);
  if (kVertexNormals && (tn.flags & 1u) != 0u)
    normal = fb.x * vec3(tn.n0x, tn.n0y, tn.n0z) + fb.y * vec3(tn.n1x, tn.n1y, tn.n1z) +
             fb.z * vec3(tn.n2x, tn.n2y, tn.n2z);
  if (dot(normal, normal) == 0.0) {
    dvec3 p0 = vertex(tri, 0);
    normal = vec3(cross(vertex(tri, 1) - p0, vertex(tri, 2) - p0));
  }
  float amplitude = shadedAmplitude(tn, s, fb, normal, fd, vec3(source));

  double cycles = r * P.invWavelength;
  if (kPhaseLattice) cycles += phaseCycles(s.phaseId, rest);
  cyclesOut = cycles;
  vec2 cis = cisCycles(cycles);
  double scale = P.weight * double(amplitude) / r;
  wave = scale * dvec2(cis);
  return true;
}
#else
// The rest point b·r in float-float, from the file's float rest positions.
vec2 ffWeighted(mat3x2 b, float r0, float r1, float r2) {
  return ffAdd(ffAdd(ffMulFloat(b[0], r0), ffMulFloat(b[1], r1)), ffMulFloat(b[2], r2));
}

// spec §5b --source cell, as the double variant (same formulas and order), in float-float.
mat3x2 cellWeights(TriangleShading s, uvec3 cells, mat3x2 b) {
  vec2 cell = P.phaseCell;
  mat3x2 centre = mat3x2(ffMul(ffAddFloat(ffFromInt(int(cells.x)), 0.5), cell),
                         ffMul(ffAddFloat(ffFromInt(int(cells.y)), 0.5), cell),
                         ffMul(ffAddFloat(ffFromInt(int(cells.z)), 0.5), cell));
  mat3x2 r0 = ff3FromFloats(vec3(s.r0x, s.r0y, s.r0z));
  mat3x2 e1 = ff3Sub(ff3FromFloats(vec3(s.r1x, s.r1y, s.r1z)), r0);
  mat3x2 e2 = ff3Sub(ff3FromFloats(vec3(s.r2x, s.r2y, s.r2z)), r0);
  mat3x2 w = ff3Sub(centre, r0);
  vec2 d11 = ff3Dot(e1, e1), d12 = ff3Dot(e1, e2), d22 = ff3Dot(e2, e2);
  vec2 d1122 = ffMul(d11, d22);
  vec2 den = ffSub(d1122, ffMul(d12, d12));
  if (!ffLess(ffMulFloat(d1122, 1e-12), den)) return b;
  vec2 w1 = ff3Dot(w, e1), w2 = ff3Dot(w, e2);
  vec2 beta1 = ffDiv(ffSub(ffMul(d22, w1), ffMul(d12, w2)), den);
  vec2 beta2 = ffDiv(ffSub(ffMul(d11, w2), ffMul(d12, w1)), den);
  return mat3x2(ffSub(ffSub(vec2(1.0, 0.0), beta1), beta2), beta1, beta2);
}

// The contribution of one ray, as the double variant. The phase (r/λ + φ/2π) is float-float;
// the wave's scale weight·A/r needs only float (amplitude errors add linearly, ~1e-7).
bool contribution(uint tri, mat3x2 origin, mat3x2 d, vec2 t, mat3x2 b, out vec2 wave,
                  out vec2 cyclesOut) {
  TriangleShading s = shading[tri];
  TriangleNormals tn = triNormals[tri];
  mat3x2 rest = mat3x2(0.0);
  uvec3 cells = uvec3(0u);  // the rest point's lattice cell
  if (kPhaseLattice || kCellSource) {
    rest = mat3x2(ffWeighted(b, s.r0x, s.r1x, s.r2x), ffWeighted(b, s.r0y, s.r1y, s.r2y),
                  ffWeighted(b, s.r0z, s.r1z, s.r2z));
    cells = restCells(tri, s, rest);
  }
  mat3x2 w = b;
  mat3x2 source = ff3Add(origin, ff3Scale(t, d));
  vec2 r = t;
  vec3 fd = ff3Hi(d);
  if (kCellSource) {
    w = cellWeights(s, cells, b);
    mat3x2 v0 = vertex(tri, 0), v1 = vertex(tri, 1), v2 = vertex(tri, 2);
    for (int k = 0; k < 3; ++k)
      source[k] = ffAdd(ffAdd(ffMul(w[0], v0[k]), ffMul(w[1], v1[k])), ffMul(w[2], v2[k]));
    mat3x2 toPoint = ff3Sub(source, origin);
    r = ffSqrt(ff3Dot(toPoint, toPoint));
    if (r.x > 0.0) fd = ff3Hi(toPoint) / r.x;
    cyclesOut = vec2(0.0);
    wave = vec2(0.0);
    if (ffLess(r, P.nearLimit)) return false;
  }
  vec3 fb = ff3Hi(w);
  vec3 normal = vec3(0.0);
  if (kVertexNormals && (tn.flags & 1u) != 0u)
    normal = fb.x * vec3(tn.n0x, tn.n0y, tn.n0z) + fb.y * vec3(tn.n1x, tn.n1y, tn.n1z) +
             fb.z * vec3(tn.n2x, tn.n2y, tn.n2z);
  if (dot(normal, normal) == 0.0) {
    mat3x2 p0 = vertex(tri, 0);
    normal = cross(ff3Hi(ff3Sub(vertex(tri, 1), p0)), ff3Hi(ff3Sub(vertex(tri, 2), p0)));
  }
  float amplitude = shadedAmplitude(tn, s, fb, normal, fd, ff3Hi(source));

  vec2 cycles = ffMul(r, P.invWavelength);
  if (kPhaseLattice) cycles = ffAddFloat(cycles, phaseCycles(s.phaseId, cells));
  cyclesOut = cycles;
  vec2 cis = cisCycles(cycles);
  wave = (P.weight.x * amplitude / r.x) * cis;
  return true;
}
#endif

// ---- Culling: the fan's rays that can meet the scene bounds --------------------------------
// A unit direction's x component is the ray's sin θ_m (spec §2), so a ray can meet the box only
// if sin θ_m lies in the range of x/|q − o| over the box, which is exact per axis because
// x/sqrt(x² + B) is monotonic in x and in B.
#if HOLOCAST_FP64
double minSquare(double lo, double hi) { return (lo <= 0.0lf && hi >= 0.0lf) ? 0.0lf : min(lo * lo, hi * hi); }
double maxSquare(double lo, double hi) { return max(lo * lo, hi * hi); }

dvec2 cosineRange(double lo, double hi, double otherMin2, double otherMax2, double near2, double far2) {
  double bMin = otherMin2 + near2, bMax = otherMax2 + far2;
  double low = lo >= 0.0lf ? lo / sqrt(lo * lo + bMax) : lo / sqrt(lo * lo + bMin);
  double high = hi >= 0.0lf ? hi / sqrt(hi * hi + bMin) : hi / sqrt(hi * hi + bMax);
  return dvec2(low, high);
}

// First fan index m with sines[m] >= value (N if none).
uint lowerBound(double value) {
  uint lo = 0u, hi = P.fanN;
  while (lo < hi) {
    uint mid = (lo + hi) / 2u;
    if (sines[mid] < value) lo = mid + 1u; else hi = mid;
  }
  return lo;
}

// Fan index window [first, last] (inclusive; first > last = empty) aligned to the stride.
uvec2 window(double lo, double hi, uint offset) {
  const double margin = 1e-12lf;
  uint first = lowerBound(lo - margin);
  uint past = lowerBound(hi + margin);
  while (past < P.fanN && sines[past] <= hi + margin) ++past;
  uint s = P.stride;
  first += (offset + s - first % s) % s;
  if (first >= past) return uvec2(1u, 0u);
  return uvec2(first, past - 1u);
}
#else
vec2 minSquare(vec2 lo, vec2 hi) {
  return (lo.x <= 0.0 && hi.x >= 0.0) ? vec2(0.0) : ffMin(ffMul(lo, lo), ffMul(hi, hi));
}
vec2 maxSquare(vec2 lo, vec2 hi) { return ffMax(ffMul(lo, lo), ffMul(hi, hi)); }

// The cosine range in float-float (a window edge moves only for a sine within ~1e-14 of it,
// far inside the window's margin of 1e-12).
mat2 cosineRange(vec2 lo, vec2 hi, vec2 otherMin2, vec2 otherMax2, vec2 near2, vec2 far2) {
  vec2 bMin = ffAdd(otherMin2, near2), bMax = ffAdd(otherMax2, far2);
  vec2 lo2 = ffMul(lo, lo), hi2 = ffMul(hi, hi);
  vec2 low = ffDiv(lo, ffSqrt(ffAdd(lo2, lo.x >= 0.0 ? bMax : bMin)));
  vec2 high = ffDiv(hi, ffSqrt(ffAdd(hi2, hi.x >= 0.0 ? bMin : bMax)));
  return mat2(low, high);
}

// First fan index m with sines[m] >= value (N if none).
uint lowerBound(vec2 value) {
  uint lo = 0u, hi = P.fanN;
  while (lo < hi) {
    uint mid = (lo + hi) / 2u;
    if (ffLess(sines[mid], value)) lo = mid + 1u; else hi = mid;
  }
  return lo;
}

// Fan index window [first, last] (inclusive; first > last = empty) aligned to the stride.
uvec2 window(mat2 range, uint offset) {
  const float margin = 1e-12;
  vec2 lo = ffAddFloat(range[0], -margin), hi = ffAddFloat(range[1], margin);
  uint first = lowerBound(lo);
  uint past = lowerBound(hi);
  while (past < P.fanN && ffLessEqual(sines[past], hi)) ++past;
  uint s = P.stride;
  first += (offset + s - first % s) % s;
  if (first >= past) return uvec2(1u, 0u);
  return uvec2(first, past - 1u);
}

// The sample's two windows (m along x, n along y), as the double variant's main computes them.
void sampleWindows(mat3x2 origin, inout uvec2 mWindow, inout uvec2 nWindow) {
  vec2 x0 = ffSub(P.boundsMinX, origin[0]), x1 = ffSub(P.boundsMaxX, origin[0]);
  vec2 y0 = ffSub(P.boundsMinY, origin[1]), y1 = ffSub(P.boundsMaxY, origin[1]);
  vec2 near2 = ffMul(P.boundsMaxZ, P.boundsMaxZ), far2 = ffMul(P.boundsMinZ, P.boundsMinZ);
  mat2 ux = cosineRange(x0, x1, minSquare(y0, y1), maxSquare(y0, y1), near2, far2);
  mat2 uy = cosineRange(y0, y1, minSquare(x0, x1), maxSquare(x0, x1), near2, far2);
  mWindow = window(ux, P.offsetA);
  nWindow = window(uy, P.offsetB);
}

// The sample position (x, y, 0) of column i, row j: (i − (W−1)/2)·p, exact in float before the
// product with the pitch.
mat3x2 sampleOrigin(uint i, uint j) {
  return mat3x2(ffMulFloat(P.pitch, float(i) - 0.5 * float(P.width - 1u)),
                ffMulFloat(P.pitch, 0.5 * float(P.height - 1u) - float(j)), vec2(0.0));
}

// The fan direction (sin θm, sin θn, −√(1 − …)); false when evanescent (spec §2).
bool fanDirection(uint m, uint n, out mat3x2 d) {
  vec2 sx = sines[m], sy = sines[n];
  vec2 q = ffSub(ffSub(vec2(1.0, 0.0), ffMul(sx, sx)), ffMul(sy, sy));
  d = mat3x2(sx, sy, ffNeg(ffSqrt(q)));
  return q.x > 0.0;
}
#endif

// Number of fan indices in the inclusive window w that the stride visits.
uint windowCount(uvec2 w) { return w.x > w.y ? 0u : (w.y - w.x) / P.stride + 1u; }

#endif
