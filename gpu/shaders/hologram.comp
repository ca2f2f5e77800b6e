// The ray-casting hologram pass: SPEC §2–§6, one invocation per hologram sample.
// Zhang, Tan, Jin, "Full parallax three-dimensional computer generated hologram with occlusion
// effect using ray casting technique", J. Phys. Conf. Ser. 415 012048 (2013).
//
// Precision (docs/precision.md): traversal of the BVH is float (boxes are padded outward on the
// host), every ray/triangle test and the hit distance t are double, so hit decisions and t
// agree with the double CPU reference (runtime/hologram_cpu.cpp); the phase is reduced to
// cycles in double, fract(t/λ + φ/2π), before any float arithmetic; the sample sum is a
// compensated (Kahan) double sum in a fixed order (no atomics), so frames are bit-identical run
// to run.
#version 460
#extension GL_GOOGLE_include_directive : require

#include "gpu/shared_types.h"

layout(local_size_x = HC_WORKGROUP_X, local_size_y = HC_WORKGROUP_Y) in;

// Variants: a scene pays only for what it uses.
layout(constant_id = 0) const bool kTextures = true;      // any material has a texture
layout(constant_id = 1) const bool kPointLights = true;   // any light is a point light
layout(constant_id = 2) const bool kPhaseLattice = true;  // false: --phase-field zero
layout(constant_id = 3) const bool kVertexNormals = true; // any triangle has vertex normals
layout(constant_id = 4) const bool kRayDump = false;      // record every ray of one column
layout(constant_id = 5) const bool kCellSource = false;   // SPEC §5b --source cell

layout(std140, set = 0, binding = 0) uniform ParamsBlock { HologramParams P; };
layout(std430, set = 0, binding = 1) readonly buffer NodesBlock { BvhNode nodes[]; };
layout(std430, set = 0, binding = 2) readonly buffer PositionsBlock { double positions[]; };
layout(std430, set = 0, binding = 3) readonly buffer ShadingBlock { TriangleShading shading[]; };
layout(std430, set = 0, binding = 4) readonly buffer MaterialsBlock { MaterialGpu materials[]; };
layout(std430, set = 0, binding = 5) readonly buffer TexelsBlock { float texels[]; };
layout(std430, set = 0, binding = 6) readonly buffer LightsBlock { LightGpu lights[]; };
layout(std430, set = 0, binding = 7) readonly buffer SinesBlock { double sines[]; };
layout(std430, set = 0, binding = 8) buffer AccumBlock { SampleAccum samples[]; };

layout(std430, set = 0, binding = 9) writeonly buffer DumpBlock { RayRecord dump[]; };
layout(std430, set = 0, binding = 10) readonly buffer NormalsBlock {
  TriangleNormals triNormals[];
};

layout(push_constant) uniform TileBlock { TilePush tile; };

const float kPi = 3.14159265358979;

// ---- SPEC §5: the phase lattice (runtime/phase_field.h, same constants) ------------------------
uint lowbias32(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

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
  float r2 = r * r;
  float s = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362880.0)))));
  float c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0 - r2 / 3628800.0))));
  int quadrant = int(q) & 3;
  if (quadrant == 0) return vec2(c, s);
  if (quadrant == 1) return vec2(-s, c);
  if (quadrant == 2) return vec2(-c, -s);
  return vec2(s, -c);
}

// ---- Watertight ray/triangle test (runtime/ray_triangle.cpp, same order of operations) ---------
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

// ---- Float slab test against a padded node box (runtime/bvh.cpp hitBox, same rule) ----------
// The ray's line must meet the box (any t), and the box's slab along the watertight test's kz
// axis must meet [tMin, tMax]: a degenerate triangle's t can lie anywhere within its kz slab,
// so clipping the usual three-slab interval could skip a triangle the reference keeps.
// Offsets box − origin are formed in double and rounded once; intervals are widened by 2^-21.
float widenTowardPlus(float t) { return t * (t >= 0.0 ? 1.000000476837158 : 0.999999523162842); }
float widenTowardMinus(float t) { return t * (t >= 0.0 ? 0.999999523162842 : 1.000000476837158); }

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

// ---- Texture and shading (SPEC §3) ----------------------------------------------------------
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

// SPEC §5b --source cell: the centre of the lattice cell that the ray hit (rest pose), projected
// onto the rest triangle's plane as weights w of its vertices; the same weights of the current
// vertices place the point source. Same formulas and order as runtime/hologram_cpu.cpp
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
  float len = length(normal);
  normal = len > 0.0 ? normal / len : -fd;
  if (dot(normal, fd) > 0.0) normal = -normal;

  vec2 uv = vec2(0.0);
  if (kTextures && (tn.flags & 2u) != 0u)
    uv = fb.x * vec2(s.u0, s.v0) + fb.y * vec2(s.u1, s.v1) + fb.z * vec2(s.u2, s.v2);
  float rho = materialLuminance(s.material, uv);

  vec3 point = vec3(source);
  float direct = 0.0;
  for (uint l = 0u; l < P.lightCount; ++l) {
    LightGpu light = lights[l];
    vec3 v = vec3(light.x, light.y, light.z);
    if (kPointLights && light.type == 1u) {
      vec3 toLight = v - point;
      float distance = length(toLight);
      if (distance == 0.0 || (light.range > 0.0 && distance > light.range)) continue;
      direct += light.intensity / (distance * distance) * max(dot(toLight / distance, normal), 0.0);
    } else if (light.type == 0u) {
      direct += light.intensity * max(dot(v, normal), 0.0);
    }
  }
  float intensity = rho * (P.ka * P.ambient + P.kd * direct);
  float amplitude = sqrt(max(intensity, 0.0));

  double cycles = r * P.invWavelength;
  if (kPhaseLattice) cycles += phaseCycles(s.phaseId, rest);
  cyclesOut = cycles;
  vec2 cis = cisCycles(cycles);
  double scale = P.weight * double(amplitude) / r;
  wave = scale * dvec2(cis);
  return true;
}

// ---- Culling: the fan's rays that can meet the scene bounds --------------------------------
// A unit direction's x component is the ray's sin θ_m (SPEC §2), so a ray can meet the box only
// if sin θ_m lies in the range of x/|q − o| over the box, which is exact per axis because
// x/sqrt(x² + B) is monotonic in x and in B.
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

// Number of fan indices in the inclusive window w that the stride visits.
uint windowCount(uvec2 w) { return w.x > w.y ? 0u : (w.y - w.x) / P.stride + 1u; }

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint localRow = gl_GlobalInvocationID.y;
  if (i >= P.width || localRow >= tile.rows) return;
  uint slot = localRow * P.width + i;
  SampleAccum state = samples[slot];
  if (state.status != HC_SAMPLE_RUNNING) return;
  uint j = tile.row0 + localRow;
  dvec3 origin = dvec3((double(i) - 0.5lf * double(P.width - 1u)) * P.pitch,
                       (0.5lf * double(P.height - 1u) - double(j)) * P.pitch, 0.0lf);

  uvec2 mWindow = uvec2(P.offsetA, P.fanN - 1u);
  uvec2 nWindow = uvec2(P.offsetB, P.fanN - 1u);
  if (P.cull != 0u && !kRayDump) {
    double x0 = P.boundsMinX - origin.x, x1 = P.boundsMaxX - origin.x;
    double y0 = P.boundsMinY - origin.y, y1 = P.boundsMaxY - origin.y;
    double near2 = P.boundsMaxZ * P.boundsMaxZ, far2 = P.boundsMinZ * P.boundsMinZ;
    dvec2 ux = cosineRange(x0, x1, minSquare(y0, y1), maxSquare(y0, y1), near2, far2);
    dvec2 uy = cosineRange(y0, y1, minSquare(x0, x1), maxSquare(x0, x1), near2, far2);
    mWindow = window(ux.x, ux.y, P.offsetA);
    nWindow = window(uy.x, uy.y, P.offsetB);
  }
  uint mCount = windowCount(mWindow);
  uint total = mCount * windowCount(nWindow);

  // Every loop iteration below counts against the budget; the sample stops at a ray boundary
  // when the budget is spent and resumes there in the next dispatch.
  uint spent = 0u;
  uint k = state.nextRay;
  dvec2 sum = dvec2(state.re, state.im);
  dvec2 compensation = dvec2(state.errorRe, state.errorIm);
  uint stack[HC_BVH_STACK];
  while (k < total && spent < tile.loopBudget) {
    uint n = nWindow.x + (k / mCount) * P.stride;
    uint m = mWindow.x + (k % mCount) * P.stride;
    ++k;
    ++spent;
    double sx = sines[m], sy = sines[n];
    double q = 1.0lf - sx * sx - sy * sy;
    bool dumping = kRayDump && i == tile.dumpColumn;
    if (dumping) dump[k - 1u] = RayRecord(0xFFFFFFFFu, 0u, 0.0lf, 0.0lf);
    if (q <= 0.0lf) continue;  // evanescent (SPEC §2)
    dvec3 d = dvec3(sx, sy, -sqrt(q));
    ++state.raysCast;
    if (dumping) dump[k - 1u].wasCast = 1u;
    Ray ray = prepareRay(origin, d);
    vec3 fd = vec3(d);
    // Zero direction components (the fan's centre ray) get a tiny stand-in, so the slab test
    // sees ±huge rather than 0 * inf = NaN.
    vec3 inv = vec3(1.0) / vec3(abs(fd.x) < 1e-30 ? 1e-30 : fd.x, abs(fd.y) < 1e-30 ? 1e-30 : fd.y,
                                abs(fd.z) < 1e-30 ? 1e-30 : fd.z);

    double tBest = 1.0e300lf;
    uint bestTri = 0xFFFFFFFFu, bestOriginal = 0xFFFFFFFFu;
    dvec3 bestB = dvec3(0.0lf);
    int sp = 0;
    stack[sp++] = 0u;
    while (sp > 0) {
      ++spent;
      BvhNode node = nodes[stack[--sp]];
      if (!hitBox(node, origin, inv, ray.kz, P.tMin, tBest)) continue;
      if (node.count > 0u) {
        for (uint t = node.first; t < node.first + node.count; ++t) {
          ++spent;
          double tHit;
          dvec3 b;
          if (!intersectTriangle(ray, t, P.tMin, 1.0e300lf, tHit, b)) continue;
          uint original = shading[t].originalIndex;
          if (tHit < tBest || (tHit == tBest && original < bestOriginal)) {
            tBest = tHit;
            bestTri = t;
            bestOriginal = original;
            bestB = b;
          }
        }
      } else {
        // Near child last so it pops first: order by the ray's direction along the axis on
        // which the children's centres differ. buildBvh keeps depth < HC_BVH_STACK.
        BvhNode a = nodes[node.first], c = nodes[node.first + 1u];
        vec3 delta = vec3(c.minX + c.maxX - a.minX - a.maxX, c.minY + c.maxY - a.minY - a.maxY,
                          c.minZ + c.maxZ - a.minZ - a.maxZ);
        bool aFirst = dot(delta, fd) > 0.0;
        stack[sp++] = aFirst ? node.first + 1u : node.first;
        stack[sp++] = aFirst ? node.first : node.first + 1u;
      }
    }
    if (bestTri == 0xFFFFFFFFu) continue;
    if (tBest < P.nearLimit) {  // within a wavelength of the sample: no point source there
      ++state.raysNear;
      continue;
    }
    double cycles;
    dvec2 wave;
    if (!contribution(bestTri, origin, d, tBest, bestB, wave, cycles)) {
      ++state.raysNear;  // --source cell: the cell's point within a wavelength of the sample
      continue;
    }
    ++state.raysHit;
    // Kahan summation (precise: no reassociation may cancel the compensation away).
    precise dvec2 y = wave - compensation;
    precise dvec2 next = sum + y;
    compensation = (next - sum) - y;
    sum = next;
    if (dumping) dump[k - 1u] = RayRecord(bestOriginal, 1u, tBest, cycles);
  }
  state.re = sum.x;
  state.im = sum.y;
  state.errorRe = compensation.x;
  state.errorIm = compensation.y;
  state.nextRay = k;
  if (k >= total) state.status = HC_SAMPLE_DONE;
  // Stopped early without spending the budget: the driver cut the loop (lavapipe's limit).
  else if (spent < tile.loopBudget) state.status = HC_SAMPLE_TRUNCATED;
  samples[slot] = state;
}
