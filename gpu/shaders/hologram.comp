// The ray-casting hologram pass: spec §2–§6, one invocation per hologram sample.
// Zhang, Tan, Jin, "Full parallax three-dimensional computer generated hologram with occlusion
// effect using ray casting technique", J. Phys. Conf. Ser. 415 012048 (2013).
//
// Precision (docs/precision.md): traversal of the BVH is float (boxes are padded outward on the
// host), every ray/triangle test and the hit distance t are double, so hit decisions and t
// agree with the double CPU reference (cgh/hologram_cpu.cpp); the phase is reduced to
// cycles in double, fract(t/λ + φ/2π), before any float arithmetic; the sample sum is a
// compensated (Kahan) double sum in a fixed order (no atomics), so frames are bit-identical run
// to run.
#version 460
#extension GL_GOOGLE_include_directive : require

#include "gpu/shared_types.h"

layout(local_size_x = HC_WORKGROUP_X, local_size_y = HC_WORKGROUP_Y) in;

#include "gpu/shaders/hologram_common.glsl"

#if HOLOCAST_FP64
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
    if (q <= 0.0lf) continue;  // evanescent (spec §2)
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
#else
// Without shaderFloat64 (HOLOCAST_FP64 = 0): the same walk in float-float (docs/precision.md,
// "Without FP64: float-float"). The sample's sum is a float-float sum of the float waves in the
// same fixed order; its error, ≈ N·2^-48 of the sum's magnitude for N rays, stays below 1e-8
// for the widest fans, so no Kahan compensation is kept (errorRe, errorIm stay 0).
void main() {
  uint i = gl_GlobalInvocationID.x;
  uint localRow = gl_GlobalInvocationID.y;
  if (i >= P.width || localRow >= tile.rows) return;
  uint slot = localRow * P.width + i;
  SampleAccum state = samples[slot];
  if (state.status != HC_SAMPLE_RUNNING) return;
  uint j = tile.row0 + localRow;
  mat3x2 origin = sampleOrigin(i, j);
  gSampleI = i;
  gSampleJ = j;

  uvec2 mWindow = uvec2(P.offsetA, P.fanN - 1u);
  uvec2 nWindow = uvec2(P.offsetB, P.fanN - 1u);
  if (P.cull != 0u && !kRayDump) sampleWindows(origin, mWindow, nWindow);
  uint mCount = windowCount(mWindow);
  uint total = mCount * windowCount(nWindow);

  uint spent = 0u;
  uint k = state.nextRay;
  vec2 sumRe = state.re, sumIm = state.im;
  uint stack[HC_BVH_STACK];
  while (k < total && spent < tile.loopBudget) {
    uint n = nWindow.x + (k / mCount) * P.stride;
    uint m = mWindow.x + (k % mCount) * P.stride;
    ++k;
    ++spent;
    bool dumping = kRayDump && i == tile.dumpColumn;
    if (dumping) dump[k - 1u] = RayRecord(0xFFFFFFFFu, 0u, vec2(0.0), vec2(0.0));
    mat3x2 d;
    if (!fanDirection(m, n, d)) continue;  // evanescent (spec §2)
    ++state.raysCast;
    if (dumping) dump[k - 1u].wasCast = 1u;
    Ray ray = prepareRay(origin, d);
    vec3 fd = ff3Hi(d);
    vec3 inv = vec3(1.0) / vec3(abs(fd.x) < 1e-30 ? 1e-30 : fd.x, abs(fd.y) < 1e-30 ? 1e-30 : fd.y,
                                abs(fd.z) < 1e-30 ? 1e-30 : fd.z);

    const vec2 far = vec2(1.0e30, 0.0);
    vec2 tBest = far;
    uint bestTri = 0xFFFFFFFFu, bestOriginal = 0xFFFFFFFFu;
    mat3x2 bestB = mat3x2(0.0);
    int sp = 0;
    stack[sp++] = 0u;
    while (sp > 0) {
      ++spent;
      BvhNode node = nodes[stack[--sp]];
      if (!hitBox(node, origin, inv, ray.kz, P.tMin, tBest)) continue;
      if (node.count > 0u) {
        for (uint t = node.first; t < node.first + node.count; ++t) {
          ++spent;
          vec2 tHit;
          mat3x2 b;
          if (!intersectTriangle(ray, t, P.tMin, far, tHit, b)) continue;
          uint original = shading[t].originalIndex;
          if (ffLess(tHit, tBest) || (ffEqual(tHit, tBest) && original < bestOriginal)) {
            tBest = tHit;
            bestTri = t;
            bestOriginal = original;
            bestB = b;
          }
        }
      } else {
        BvhNode a = nodes[node.first], c = nodes[node.first + 1u];
        vec3 delta = vec3(c.minX + c.maxX - a.minX - a.maxX, c.minY + c.maxY - a.minY - a.maxY,
                          c.minZ + c.maxZ - a.minZ - a.maxZ);
        bool aFirst = dot(delta, fd) > 0.0;
        stack[sp++] = aFirst ? node.first + 1u : node.first;
        stack[sp++] = aFirst ? node.first : node.first + 1u;
      }
    }
    if (bestTri == 0xFFFFFFFFu) continue;
    if (ffLess(tBest, P.nearLimit)) {  // within a wavelength of the sample: no point source there
      ++state.raysNear;
      continue;
    }
    vec2 cycles;
    vec2 wave;
    gRayM = m;
    gRayN = n;
    const bool contributes = contribution(bestTri, origin, d, tBest, bestB, wave, cycles);
    spent += gExactSteps;  // the exact phase-cell fallback's loop iterations, if it ran
    gExactSteps = 0u;
    if (!contributes) {
      ++state.raysNear;  // --source cell: the cell's point within a wavelength of the sample
      continue;
    }
    ++state.raysHit;
    sumRe = ffAddFloat(sumRe, wave.x);
    sumIm = ffAddFloat(sumIm, wave.y);
    if (dumping) dump[k - 1u] = RayRecord(bestOriginal, 1u, tBest, cycles);
  }
  state.re = sumRe;
  state.im = sumIm;
  state.errorRe = vec2(0.0);
  state.errorIm = vec2(0.0);
  state.exactFallbacks += gExactCells;
  state.nextRay = k;
  if (k >= total) state.status = HC_SAMPLE_DONE;
  else if (spent < tile.loopBudget) state.status = HC_SAMPLE_TRUNCATED;
  samples[slot] = state;
}
#endif
