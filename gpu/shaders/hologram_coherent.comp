// The direction-coherent hologram kernel: the same hologram as hologram.comp (the
// per-ray kernel) and the CPU reference, computed direction-major.
//
// A workgroup owns a tile of HC_COHERENT_TILE x HC_COHERENT_TILE samples and walks the union of
// its samples' culling windows in the reference order (n outer, m inner); every sample takes the
// directions of its own window only, so each sample still sums its own rays in its own order
// (bit-identical sums, the same rays cast). For one direction d all rays of the tile are
// parallel, so "which triangles can a ray of this tile hit along d" is one question per
// (tile, direction): invocation 0 answers it with a beam traversal of the BVH (each node box and
// then each triangle projected along d onto z = 0, x' = x − z·dx/dz, compared with the tile's
// rectangle of sample positions, padded so that it can only keep extra triangles), writes the
// candidates to shared memory, and the workgroup forms per candidate, in double on the uniform
// path, the three watertight edge functions at the tile's first sample and their gradients in
// the sample position (for a fixed d they are affine in it), with an error bound. Every sample
// then evaluates them in float with two FMAs each: a sign certain beyond the bound rejects the
// triangle (most candidates); what is not certainly rejected takes the reference's own double
// test (cgh/ray_triangle.cpp, the same function as the per-ray kernel), so hit decisions,
// t, ties and barycentrics are the reference's bit for bit. Decisions the float filter could not
// make (a sign within its bound) are counted in SampleAccum::exactFallbacks. docs/precision.md
// gives the bound and why it is one.
//
// Resumable: the tile's position in its direction sequence is every sample's nextRay; a
// dispatch stops at a direction boundary when the (workgroup-uniform) loop budget is spent.
#version 460
#extension GL_GOOGLE_include_directive : require

#include "gpu/shared_types.h"

layout(local_size_x = HC_COHERENT_TILE, local_size_y = HC_COHERENT_TILE) in;

#include "gpu/shaders/hologram_common.glsl"

shared uint sTri[HC_COHERENT_CHUNK];  // candidates of the current chunk (slot indices)
shared float sNear[HC_COHERENT_CHUNK];  // a lower bound on the t of any hit of the candidate
shared vec4 sE0[HC_COHERENT_CHUNK];   // U, V, W at the tile's first sample; near bound
shared vec4 sG1[HC_COHERENT_CHUNK];   // dU/dq1, dV/dq1, dW/dq1
shared uint sCandidate[HC_COHERENT_CHUNK];  // the slot index, copied from sTri for the tests
shared vec4 sG2[HC_COHERENT_CHUNK];   // dU/dq2, dV/dq2, dW/dq2
shared vec4 sBound[HC_COHERENT_CHUNK];  // error bounds of U, V, W over the tile
shared uint sCount, sMore, sSpent, sAloneSpent;
shared uint sWindow[4];  // union of the samples' windows: m first, m last, n first, n last

#if HOLOCAST_FP64
const double kUnitFloat = 5.9604644775390625e-8lf;    // 2^-24
const double kUnitDouble = 1.1102230246251565e-16lf;  // 2^-53
#endif

// The projection along d (ratios r = (dx/dz, dy/dz)) of a point onto z = 0: the origin of the
// ray along d through it.
vec2 project(vec3 p, vec2 r) { return p.xy - p.z * r; }

// Can a ray along d from a sample in the tile's rectangle meet the box [lo, hi]? Float, padded
// by 1e-6 of the magnitudes involved (float rounding here is below 1e-6 of them; the reference
// accepts rays at most ~1e-15 of them outside a triangle).
bool boxInBeam(vec3 lo, vec3 hi, vec2 r, vec4 rect) {
  vec2 zr0 = lo.z * r, zr1 = hi.z * r;
  vec2 pLo = lo.xy - max(zr0, zr1), pHi = hi.xy - min(zr0, zr1);
  vec2 pad = 1e-6 * (max(abs(lo.xy), abs(hi.xy)) + max(abs(lo.z), abs(hi.z)) * abs(r) +
                     max(abs(rect.xy), abs(rect.zw))) + 1e-12;
  return all(lessThanEqual(pLo - pad, rect.zw)) && all(greaterThanEqual(pHi + pad, rect.xy));
}

#if HOLOCAST_FP64
// Also returns a lower bound on the hit distance of any ray along d (dz < 0) that meets the
// triangle: t = z/dz at the hit point, z ≤ the largest vertex z (rounded up).
bool triangleInBeam(uint t, vec2 r, vec4 rect, float dz, out float near) {
  vec3 a = vec3(vertex(t, 0)), b = vec3(vertex(t, 1)), c = vec3(vertex(t, 2));
  double zTop = max(max(positions[9u * t + 2u], positions[9u * t + 5u]), positions[9u * t + 8u]);
  near = zTop >= 0.0lf ? 0.0 : float(zTop / double(dz)) * 0.99999;
  vec3 lo = min(min(a, b), c), hi = max(max(a, b), c);
  vec2 pa = project(a, r), pb = project(b, r), pc = project(c, r);
  vec2 pLo = min(min(pa, pb), pc), pHi = max(max(pa, pb), pc);
  vec2 pad = 1e-6 * (max(abs(lo.xy), abs(hi.xy)) + max(abs(lo.z), abs(hi.z)) * abs(r) +
                     max(abs(rect.xy), abs(rect.zw))) + 1e-12;
  return all(lessThanEqual(pLo - pad, rect.zw)) && all(greaterThanEqual(pHi + pad, rect.xy));
}

// The per-ray kernel's traversal for one sample, from its nearest hit so far: what a direction
// falls back to when its beam holds too many candidates for one dispatch's loop budget
// (thousands of tiny triangles). Testing a triangle twice changes nothing (the nearest hit is a
// minimum over (t, original index)), so it may restart from the root. Returns the iterations.
uint traceAlone(Ray ray, dvec3 origin, dvec3 d, inout double tBest, inout uint bestTri,
                inout uint bestOriginal, inout dvec3 bestB) {
  vec3 fd = vec3(d);
  vec3 inv = vec3(1.0) / vec3(abs(fd.x) < 1e-30 ? 1e-30 : fd.x, abs(fd.y) < 1e-30 ? 1e-30 : fd.y,
                              abs(fd.z) < 1e-30 ? 1e-30 : fd.z);
  uint stack[HC_BVH_STACK];
  uint spent = 0u;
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
      BvhNode a = nodes[node.first], c = nodes[node.first + 1u];
      vec3 delta = vec3(c.minX + c.maxX - a.minX - a.maxX, c.minY + c.maxY - a.minY - a.maxY,
                        c.minZ + c.maxZ - a.minZ - a.maxZ);
      bool aFirst = dot(delta, fd) > 0.0;
      stack[sp++] = aFirst ? node.first + 1u : node.first;
      stack[sp++] = aFirst ? node.first : node.first + 1u;
    }
  }
  return spent;
}
#else
// The exact test's own error, float-float: each operation is within a few units of 2^-48 of its
// exact result, so 2^-44 stands for the double variant's 2^-53 in the bound (docs/precision.md);
// that term stays far below the float evaluation's, so the filter decides as often as in double.
const float kUnitFloat = 5.9604644775390625e-8;  // 2^-24
const float kUnitExact = 5.684341886080802e-14;  // 2^-44

bool triangleInBeam(uint t, vec2 r, vec4 rect, float dz, out float near) {
  vec3 a = ff3Hi(vertex(t, 0)), b = ff3Hi(vertex(t, 1)), c = ff3Hi(vertex(t, 2));
  vec2 zTop = ffMax(ffMax(positions[9u * t + 2u], positions[9u * t + 5u]), positions[9u * t + 8u]);
  // t = z/dz: the float quotient is within a few ulps, far inside the 1e-5 taken off.
  near = zTop.x >= 0.0 ? 0.0 : (zTop.x / dz) * 0.99999;
  vec3 lo = min(min(a, b), c), hi = max(max(a, b), c);
  vec2 pa = project(a, r), pb = project(b, r), pc = project(c, r);
  vec2 pLo = min(min(pa, pb), pc), pHi = max(max(pa, pb), pc);
  vec2 pad = 1e-6 * (max(abs(lo.xy), abs(hi.xy)) + max(abs(lo.z), abs(hi.z)) * abs(r) +
                     max(abs(rect.xy), abs(rect.zw))) + 1e-12;
  return all(lessThanEqual(pLo - pad, rect.zw)) && all(greaterThanEqual(pHi + pad, rect.xy));
}

uint traceAlone(Ray ray, mat3x2 origin, mat3x2 d, inout vec2 tBest, inout uint bestTri,
                inout uint bestOriginal, inout mat3x2 bestB) {
  vec3 fd = ff3Hi(d);
  vec3 inv = vec3(1.0) / vec3(abs(fd.x) < 1e-30 ? 1e-30 : fd.x, abs(fd.y) < 1e-30 ? 1e-30 : fd.y,
                              abs(fd.z) < 1e-30 ? 1e-30 : fd.z);
  uint stack[HC_BVH_STACK];
  uint spent = 0u;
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
        if (!intersectTriangle(ray, t, P.tMin, vec2(1.0e30, 0.0), tHit, b)) continue;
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
  return spent;
}
#endif

#if HOLOCAST_FP64
void main() {
  const uint lane = gl_LocalInvocationIndex;
  const uint i0 = gl_WorkGroupID.x * HC_COHERENT_TILE;
  const uint localRow0 = gl_WorkGroupID.y * HC_COHERENT_TILE;
  const uint i = i0 + gl_LocalInvocationID.x;
  const uint localRow = localRow0 + gl_LocalInvocationID.y;
  // Invocations outside the hologram take part in the barriers and do nothing else.
  const bool valid = i < P.width && localRow < tile.rows;
  const uint slot = localRow * P.width + i;
  const uint j = tile.row0 + localRow;
  const uint iLast = min(i0 + HC_COHERENT_TILE - 1u, P.width - 1u);
  const uint jFirst = tile.row0 + localRow0;
  const uint jLast = tile.row0 + min(localRow0 + HC_COHERENT_TILE - 1u, tile.rows - 1u);

  SampleAccum state;
  if (valid) state = samples[slot];
  // The tile's position in its sequence: the first sample's (all samples of a tile hold the
  // same). Read before the first barrier, so before any invocation writes it back.
  uint k = samples[localRow0 * P.width + i0].nextRay;
  const bool running = valid && state.status == HC_SAMPLE_RUNNING;

  dvec3 origin = dvec3((double(i) - 0.5lf * double(P.width - 1u)) * P.pitch,
                       (0.5lf * double(P.height - 1u) - double(j)) * P.pitch, 0.0lf);
  const dvec3 tileOrigin = dvec3((double(i0) - 0.5lf * double(P.width - 1u)) * P.pitch,
                                 (0.5lf * double(P.height - 1u) - double(jFirst)) * P.pitch, 0.0lf);
  // The tile's rectangle of sample positions (x lo, y lo, x hi, y hi).
  const vec4 rect = vec4(float(tileOrigin.x),
                         float((0.5lf * double(P.height - 1u) - double(jLast)) * P.pitch),
                         float((double(iLast) - 0.5lf * double(P.width - 1u)) * P.pitch),
                         float(tileOrigin.y));
  const double tileSpan = double(HC_COHERENT_TILE - 1u) * P.pitch;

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
  if (lane == 0u) {
    sWindow[0] = 0xFFFFFFFFu;
    sWindow[1] = 0u;
    sWindow[2] = 0xFFFFFFFFu;
    sWindow[3] = 0u;
  }
  barrier();
  // Integer min/max: the union does not depend on the order of the atomics.
  if (valid && mWindow.x <= mWindow.y && nWindow.x <= nWindow.y) {
    atomicMin(sWindow[0], mWindow.x);
    atomicMax(sWindow[1], mWindow.y);
    atomicMin(sWindow[2], nWindow.x);
    atomicMax(sWindow[3], nWindow.y);
  }
  barrier();
  const uvec2 mUnion = uvec2(sWindow[0], sWindow[1]);
  const uvec2 nUnion = uvec2(sWindow[2], sWindow[3]);
  const uint mCount = windowCount(mUnion);
  const uint total = mCount * windowCount(nUnion);

  uint spent = 0u;
  dvec2 sum = running ? dvec2(state.re, state.im) : dvec2(0.0lf);
  dvec2 compensation = running ? dvec2(state.errorRe, state.errorIm) : dvec2(0.0lf);
  uint stack[HC_BVH_STACK];  // invocation 0's traversal
  while (k < total && spent < tile.loopBudget) {  // uniform
    const uint n = nUnion.x + (k / mCount) * P.stride;
    const uint m = mUnion.x + (k % mCount) * P.stride;
    ++k;
    ++spent;
    const bool mine = running && m >= mWindow.x && m <= mWindow.y && n >= nWindow.x &&
                      n <= nWindow.y;
    const bool dumping = kRayDump && mine && i == tile.dumpColumn;
    if (dumping) dump[k - 1u] = RayRecord(0xFFFFFFFFu, 0u, 0.0lf, 0.0lf);
    const double sx = sines[m], sy = sines[n];
    const double q = 1.0lf - sx * sx - sy * sy;
    if (q <= 0.0lf) continue;  // evanescent (spec §2), for the whole tile
    const dvec3 d = dvec3(sx, sy, -sqrt(q));
    if (mine) ++state.raysCast;
    if (dumping) dump[k - 1u].wasCast = 1u;
    const Ray ray = prepareRay(origin, d);  // the same for every sample but the origin
    const vec2 ratio = vec2(d.xy / d.z);
    // The sample's offset from the tile's first sample in the sheared frame of the watertight
    // test: A_x(sample) = A_x(tile origin) − dq.x, A_y likewise (exact algebra).
    const dvec3 dOrigin = origin - tileOrigin;
    const vec2 dq = vec2(float(dOrigin[ray.kx] - ray.sx * dOrigin[ray.kz]),
                         float(dOrigin[ray.ky] - ray.sy * dOrigin[ray.kz]));
    const double reach = tileSpan * (1.0lf + max(abs(ray.sx), abs(ray.sy))) * 1.001lf;

    double tBest = 1.0e300lf;
    uint bestTri = 0xFFFFFFFFu, bestOriginal = 0xFFFFFFFFu;
    dvec3 bestB = dvec3(0.0lf);
    // Invocation 0's traversal state: the stack and the rest of the current leaf.
    int sp = 0;
    uint leafNext = 0u, leafEnd = 0u;
    if (lane == 0u) stack[sp++] = 0u;
    bool more = true, alone = false;
    uint directionSpent = 0u;
    while (more) {  // uniform: one chunk of candidates per iteration
      if (lane == 0u) {
        uint found = 0u, iterations = 0u;
        while (found < HC_COHERENT_CHUNK && iterations < 512u) {
          ++iterations;
          if (leafNext < leafEnd) {
            uint t = leafNext++;
            float near;
            if (triangleInBeam(t, ratio, rect, float(d.z), near)) {
              // Kept sorted by the near bound (short lists), so near hits come first and the
              // samples skip what lies behind their nearest hit.
              uint at = found++;
              if (found <= 16u)
                while (at > 0u && sNear[at - 1u] > near) {
                  sTri[at] = sTri[at - 1u];
                  sNear[at] = sNear[at - 1u];
                  --at;
                  ++iterations;
                }
              sTri[at] = t;
              sNear[at] = near;
            }
            continue;
          }
          if (sp == 0) break;
          BvhNode node = nodes[stack[--sp]];
          if (!boxInBeam(vec3(node.minX, node.minY, node.minZ),
                         vec3(node.maxX, node.maxY, node.maxZ), ratio, rect))
            continue;
          if (node.count > 0u) {
            leafNext = node.first;
            leafEnd = node.first + node.count;
          } else {
            stack[sp++] = node.first + 1u;
            stack[sp++] = node.first;
          }
        }
        sCount = found;
        sMore = (leafNext < leafEnd || sp > 0) ? 1u : 0u;
        sSpent = iterations;
      }
      barrier();
      const uint count = sCount;
      more = sMore != 0u;
      spent += sSpent + count + 1u;
      directionSpent += sSpent + count + 1u;
      if (more && directionSpent > 2048u) {  // uniform: a long list, see traceAlone
        more = false;
        alone = true;
      }
      if (count == 0u) continue;  // uniform: nothing in this chunk's part of the beam
      if (lane < count) {
        // The candidate's edge functions at the tile's first sample and their gradients, in
        // double, with the bound of docs/precision.md.
        const uint t = sTri[lane];
        const dvec3 A = vertex(t, 0) - tileOrigin, B = vertex(t, 1) - tileOrigin,
                    C = vertex(t, 2) - tileOrigin;
        const double Xa = A[ray.kx] - ray.sx * A[ray.kz], Ya = A[ray.ky] - ray.sy * A[ray.kz];
        const double Xb = B[ray.kx] - ray.sx * B[ray.kz], Yb = B[ray.ky] - ray.sy * B[ray.kz];
        const double Xc = C[ray.kx] - ray.sx * C[ray.kz], Yc = C[ray.ky] - ray.sy * C[ray.kz];
        const dvec3 e0 = dvec3(Xc * Yb - Yc * Xb, Xa * Yc - Ya * Xc, Xb * Ya - Yb * Xa);
        const dvec3 g1 = dvec3(Yc - Yb, Ya - Yc, Yb - Ya);
        const dvec3 g2 = dvec3(Xb - Xc, Xc - Xa, Xa - Xb);
        const dvec3 ax = abs(dvec3(A[ray.kx], B[ray.kx], C[ray.kx])) +
                         abs(ray.sx) * abs(dvec3(A[ray.kz], B[ray.kz], C[ray.kz]));
        const dvec3 ay = abs(dvec3(A[ray.ky], B[ray.ky], C[ray.ky])) +
                         abs(ray.sy) * abs(dvec3(A[ray.kz], B[ray.kz], C[ray.kz]));
        const double L = max(max(max(ax.x, ax.y), ax.z), max(max(ay.x, ay.y), ay.z)) + 2.0lf * reach;
        const dvec3 bound = 8.0lf * kUnitFloat * (abs(e0) + (abs(g1) + abs(g2)) * reach) +
                            64.0lf * kUnitDouble * L * L;
        // The test phase reads the candidate from here, not from sTri/sNear, which invocation 0
        // refills for the next chunk while the others are still testing this one.
        sE0[lane] = vec4(vec3(e0), sNear[lane]);
        sG1[lane] = vec4(vec3(g1), 0.0);
        sCandidate[lane] = t;
        sG2[lane] = vec4(vec3(g2), 0.0);
        // Rounded to float and then raised by 2^-17 relative: still a bound.
        sBound[lane] = vec4(vec3(bound) * 1.0000076, 0.0);
      }
      barrier();
      if (mine) {
        for (uint c = 0u; c < count; ++c) {
          // Behind the nearest hit so far: cannot be nearer, nor tie (strictly behind).
          // (kz = z only: then t is a convex combination of the vertices' z/dz even for a
          // degenerate triangle, so the bound holds for the reference's t too.)
          if (ray.kz == 2 && double(sE0[c].w) > tBest) continue;
          const vec3 e = sE0[c].xyz + sG1[c].xyz * dq.x + sG2[c].xyz * dq.y;
          const vec3 bound = sBound[c].xyz;
          const bvec3 positive = greaterThan(e, bound), negative = lessThan(e, -bound);
          if (any(positive) && any(negative)) continue;  // certainly outside
          if (!all(positive) && !all(negative)) ++state.exactFallbacks;
          const uint t = sCandidate[c];
          double tHit;
          dvec3 b;
          if (!intersectTriangle(ray, t, P.tMin, 1.0e300lf, tHit, b)) continue;
          const uint original = shading[t].originalIndex;
          if (tHit < tBest || (tHit == tBest && original < bestOriginal)) {
            tBest = tHit;
            bestTri = t;
            bestOriginal = original;
            bestB = b;
          }
        }
      }
    }
    if (alone) {  // uniform
      // Every sample finishes the direction on its own; the dispatch's budget counts the
      // slowest (integer max: order-independent).
      if (lane == 0u) sAloneSpent = 0u;
      barrier();
      if (mine) atomicMax(sAloneSpent, traceAlone(ray, origin, d, tBest, bestTri, bestOriginal, bestB));
      barrier();
      spent += sAloneSpent;
      barrier();  // everyone has read it before invocation 0 resets it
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
    precise dvec2 y = wave - compensation;
    precise dvec2 next = sum + y;
    compensation = (next - sum) - y;
    sum = next;
    if (dumping) dump[k - 1u] = RayRecord(bestOriginal, 1u, tBest, cycles);
  }
  if (!valid) return;
  if (running) {
    state.re = sum.x;
    state.im = sum.y;
    state.errorRe = compensation.x;
    state.errorIm = compensation.y;
  }
  state.nextRay = k;
  if (state.status == HC_SAMPLE_RUNNING) {
    if (k >= total) state.status = HC_SAMPLE_DONE;
    // Stopped early without spending the budget: the driver cut the loop (lavapipe's limit).
    else if (spent < tile.loopBudget) state.status = HC_SAMPLE_TRUNCATED;
  }
  samples[slot] = state;
}
#else
void main() {
  const uint lane = gl_LocalInvocationIndex;
  const uint i0 = gl_WorkGroupID.x * HC_COHERENT_TILE;
  const uint localRow0 = gl_WorkGroupID.y * HC_COHERENT_TILE;
  const uint i = i0 + gl_LocalInvocationID.x;
  const uint localRow = localRow0 + gl_LocalInvocationID.y;
  // Invocations outside the hologram take part in the barriers and do nothing else.
  const bool valid = i < P.width && localRow < tile.rows;
  const uint slot = localRow * P.width + i;
  const uint j = tile.row0 + localRow;
  const uint iLast = min(i0 + HC_COHERENT_TILE - 1u, P.width - 1u);
  const uint jFirst = tile.row0 + localRow0;
  const uint jLast = tile.row0 + min(localRow0 + HC_COHERENT_TILE - 1u, tile.rows - 1u);

  SampleAccum state;
  if (valid) state = samples[slot];
  // The tile's position in its sequence: the first sample's (all samples of a tile hold the
  // same). Read before the first barrier, so before any invocation writes it back.
  uint k = samples[localRow0 * P.width + i0].nextRay;
  const bool running = valid && state.status == HC_SAMPLE_RUNNING;

  mat3x2 origin = sampleOrigin(i, j);
  gSampleI = i;
  gSampleJ = j;
  const mat3x2 tileOrigin = sampleOrigin(i0, jFirst);
  // The tile's rectangle of sample positions (x lo, y lo, x hi, y hi).
  const vec4 rect = vec4(tileOrigin[0].x, sampleOrigin(iLast, jLast)[1].x,
                         sampleOrigin(iLast, jLast)[0].x, tileOrigin[1].x);
  const float tileSpan = float(HC_COHERENT_TILE - 1u) * P.pitch.x;

  uvec2 mWindow = uvec2(P.offsetA, P.fanN - 1u);
  uvec2 nWindow = uvec2(P.offsetB, P.fanN - 1u);
  if (P.cull != 0u && !kRayDump) sampleWindows(origin, mWindow, nWindow);
  if (lane == 0u) {
    sWindow[0] = 0xFFFFFFFFu;
    sWindow[1] = 0u;
    sWindow[2] = 0xFFFFFFFFu;
    sWindow[3] = 0u;
  }
  barrier();
  // Integer min/max: the union does not depend on the order of the atomics.
  if (valid && mWindow.x <= mWindow.y && nWindow.x <= nWindow.y) {
    atomicMin(sWindow[0], mWindow.x);
    atomicMax(sWindow[1], mWindow.y);
    atomicMin(sWindow[2], nWindow.x);
    atomicMax(sWindow[3], nWindow.y);
  }
  barrier();
  const uvec2 mUnion = uvec2(sWindow[0], sWindow[1]);
  const uvec2 nUnion = uvec2(sWindow[2], sWindow[3]);
  const uint mCount = windowCount(mUnion);
  const uint total = mCount * windowCount(nUnion);

  uint spent = 0u;
  vec2 sumRe = running ? state.re : vec2(0.0), sumIm = running ? state.im : vec2(0.0);
  uint stack[HC_BVH_STACK];  // invocation 0's traversal
  while (k < total && spent < tile.loopBudget) {  // uniform
    const uint n = nUnion.x + (k / mCount) * P.stride;
    const uint m = mUnion.x + (k % mCount) * P.stride;
    ++k;
    ++spent;
    const bool mine = running && m >= mWindow.x && m <= mWindow.y && n >= nWindow.x &&
                      n <= nWindow.y;
    const bool dumping = kRayDump && mine && i == tile.dumpColumn;
    if (dumping) dump[k - 1u] = RayRecord(0xFFFFFFFFu, 0u, vec2(0.0), vec2(0.0));
    mat3x2 d;
    if (!fanDirection(m, n, d)) continue;  // evanescent (spec §2), for the whole tile
    if (mine) ++state.raysCast;
    if (dumping) dump[k - 1u].wasCast = 1u;
    const Ray ray = prepareRay(origin, d);  // the same for every sample but the origin
    const vec2 ratio = vec2(d[0].x, d[1].x) / d[2].x;
    // The sample's offset from the tile's first sample in the sheared frame of the watertight
    // test: A_x(sample) = A_x(tile origin) − dq.x, A_y likewise (exact algebra).
    const mat3x2 dOrigin = ff3Sub(origin, tileOrigin);
    const vec2 dq = vec2(ffSub(dOrigin[ray.kx], ffMul(ray.sx, dOrigin[ray.kz])).x,
                         ffSub(dOrigin[ray.ky], ffMul(ray.sy, dOrigin[ray.kz])).x);
    const float reach = tileSpan * (1.0 + max(abs(ray.sx.x), abs(ray.sy.x))) * 1.001;

    const vec2 far = vec2(1.0e30, 0.0);
    vec2 tBest = far;
    uint bestTri = 0xFFFFFFFFu, bestOriginal = 0xFFFFFFFFu;
    mat3x2 bestB = mat3x2(0.0);
    // Invocation 0's traversal state: the stack and the rest of the current leaf.
    int sp = 0;
    uint leafNext = 0u, leafEnd = 0u;
    if (lane == 0u) stack[sp++] = 0u;
    bool more = true, alone = false;
    uint directionSpent = 0u;
    while (more) {  // uniform: one chunk of candidates per iteration
      if (lane == 0u) {
        uint found = 0u, iterations = 0u;
        while (found < HC_COHERENT_CHUNK && iterations < 512u) {
          ++iterations;
          if (leafNext < leafEnd) {
            uint t = leafNext++;
            float near;
            if (triangleInBeam(t, ratio, rect, d[2].x, near)) {
              // Kept sorted by the near bound (short lists), so near hits come first and the
              // samples skip what lies behind their nearest hit.
              uint at = found++;
              if (found <= 16u)
                while (at > 0u && sNear[at - 1u] > near) {
                  sTri[at] = sTri[at - 1u];
                  sNear[at] = sNear[at - 1u];
                  --at;
                  ++iterations;
                }
              sTri[at] = t;
              sNear[at] = near;
            }
            continue;
          }
          if (sp == 0) break;
          BvhNode node = nodes[stack[--sp]];
          if (!boxInBeam(vec3(node.minX, node.minY, node.minZ),
                         vec3(node.maxX, node.maxY, node.maxZ), ratio, rect))
            continue;
          if (node.count > 0u) {
            leafNext = node.first;
            leafEnd = node.first + node.count;
          } else {
            stack[sp++] = node.first + 1u;
            stack[sp++] = node.first;
          }
        }
        sCount = found;
        sMore = (leafNext < leafEnd || sp > 0) ? 1u : 0u;
        sSpent = iterations;
      }
      barrier();
      const uint count = sCount;
      more = sMore != 0u;
      spent += sSpent + count + 1u;
      directionSpent += sSpent + count + 1u;
      if (more && directionSpent > 2048u) {  // uniform: a long list, see traceAlone
        more = false;
        alone = true;
      }
      if (count == 0u) continue;  // uniform: nothing in this chunk's part of the beam
      if (lane < count) {
        // The candidate's edge functions at the tile's first sample and their gradients, in
        // double, with the bound of docs/precision.md.
        const uint t = sTri[lane];
        const mat3x2 A = ff3Sub(vertex(t, 0), tileOrigin), B = ff3Sub(vertex(t, 1), tileOrigin),
                     C = ff3Sub(vertex(t, 2), tileOrigin);
        const vec2 Xa = ffSub(A[ray.kx], ffMul(ray.sx, A[ray.kz])), Ya = ffSub(A[ray.ky], ffMul(ray.sy, A[ray.kz]));
        const vec2 Xb = ffSub(B[ray.kx], ffMul(ray.sx, B[ray.kz])), Yb = ffSub(B[ray.ky], ffMul(ray.sy, B[ray.kz]));
        const vec2 Xc = ffSub(C[ray.kx], ffMul(ray.sx, C[ray.kz])), Yc = ffSub(C[ray.ky], ffMul(ray.sy, C[ray.kz]));
        const vec3 e0 = vec3(ffSub(ffMul(Xc, Yb), ffMul(Yc, Xb)).x, ffSub(ffMul(Xa, Yc), ffMul(Ya, Xc)).x,
                             ffSub(ffMul(Xb, Ya), ffMul(Yb, Xa)).x);
        const vec3 g1 = vec3(ffSub(Yc, Yb).x, ffSub(Ya, Yc).x, ffSub(Yb, Ya).x);
        const vec3 g2 = vec3(ffSub(Xb, Xc).x, ffSub(Xc, Xa).x, ffSub(Xa, Xb).x);
        const vec3 az = abs(vec3(A[ray.kz].x, B[ray.kz].x, C[ray.kz].x));
        const vec3 ax = abs(vec3(A[ray.kx].x, B[ray.kx].x, C[ray.kx].x)) + abs(ray.sx.x) * az;
        const vec3 ay = abs(vec3(A[ray.ky].x, B[ray.ky].x, C[ray.ky].x)) + abs(ray.sy.x) * az;
        // L from the rounded halves, raised by 2^-20 to stay above the exact magnitudes.
        const float L = (max(max(max(ax.x, ax.y), ax.z), max(max(ay.x, ay.y), ay.z)) + 2.0 * reach) *
                        1.000001;
        // Evaluated in float: a few roundings of relative 2^-24 each, covered below by 2^-17.
        const vec3 bound = 8.0 * kUnitFloat * (abs(e0) + (abs(g1) + abs(g2)) * reach) +
                           64.0 * kUnitExact * L * L;
        // The test phase reads the candidate from here, not from sTri/sNear, which invocation 0
        // refills for the next chunk while the others are still testing this one.
        sE0[lane] = vec4(vec3(e0), sNear[lane]);
        sG1[lane] = vec4(vec3(g1), 0.0);
        sCandidate[lane] = t;
        sG2[lane] = vec4(vec3(g2), 0.0);
        // Rounded to float and then raised by 2^-17 relative: still a bound.
        sBound[lane] = vec4(bound * 1.0000076, 0.0);
      }
      barrier();
      if (mine) {
        for (uint c = 0u; c < count; ++c) {
          // Behind the nearest hit so far: cannot be nearer, nor tie (strictly behind).
          // (kz = z only: then t is a convex combination of the vertices' z/dz even for a
          // degenerate triangle, so the bound holds for the reference's t too.)
          if (ray.kz == 2 && ffLess(tBest, ffFromFloat(sE0[c].w))) continue;
          const vec3 e = sE0[c].xyz + sG1[c].xyz * dq.x + sG2[c].xyz * dq.y;
          const vec3 bound = sBound[c].xyz;
          const bvec3 positive = greaterThan(e, bound), negative = lessThan(e, -bound);
          if (any(positive) && any(negative)) continue;  // certainly outside
          if (!all(positive) && !all(negative)) ++state.exactFallbacks;
          const uint t = sCandidate[c];
          vec2 tHit;
          mat3x2 b;
          if (!intersectTriangle(ray, t, P.tMin, far, tHit, b)) continue;
          const uint original = shading[t].originalIndex;
          if (ffLess(tHit, tBest) || (ffEqual(tHit, tBest) && original < bestOriginal)) {
            tBest = tHit;
            bestTri = t;
            bestOriginal = original;
            bestB = b;
          }
        }
      }
    }
    if (alone) {  // uniform
      // Every sample finishes the direction on its own; the dispatch's budget counts the
      // slowest (integer max: order-independent).
      if (lane == 0u) sAloneSpent = 0u;
      barrier();
      if (mine) atomicMax(sAloneSpent, traceAlone(ray, origin, d, tBest, bestTri, bestOriginal, bestB));
      barrier();
      spent += sAloneSpent;
      barrier();  // everyone has read it before invocation 0 resets it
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
    if (!contribution(bestTri, origin, d, tBest, bestB, wave, cycles)) {
      ++state.raysNear;  // --source cell: the cell's point within a wavelength of the sample
      continue;
    }
    ++state.raysHit;
    sumRe = ffAddFloat(sumRe, wave.x);
    sumIm = ffAddFloat(sumIm, wave.y);
    if (dumping) dump[k - 1u] = RayRecord(bestOriginal, 1u, tBest, cycles);
  }
  if (!valid) return;
  if (running) {
    state.re = sumRe;
    state.im = sumIm;
    state.errorRe = vec2(0.0);
    state.errorIm = vec2(0.0);
    state.exactFallbacks += gExactCells;
  }
  state.nextRay = k;
  if (state.status == HC_SAMPLE_RUNNING) {
    if (k >= total) state.status = HC_SAMPLE_DONE;
    // Stopped early without spending the budget: the driver cut the loop (lavapipe's limit).
    else if (spent < tile.loopBudget) state.status = HC_SAMPLE_TRUNCATED;
  }
  samples[slot] = state;
}
#endif
