// Structs and constants read by both C++ and GLSL (gpu/shaders/hologram.comp includes this file).
// Only scalar members, so std430/std140 lay them out exactly as C++ does; the static_asserts
// pin sizes and offsets. Units: SI (metres, radians).
#ifndef HOLOCAST_GPU_SHARED_TYPES_H
#define HOLOCAST_GPU_SHARED_TYPES_H

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
namespace holocast::gpu {
using uint = uint32_t;
#endif

// HC_F64: a real the host gives in double. The shaders are compiled twice (CMakeLists.txt):
// HOLOCAST_FP64 = 1 (the default) reads it as a double; HOLOCAST_FP64 = 0, for devices without
// shaderFloat64, as a float-float pair vec2(hi, lo) (gpu/shaders/float_float.glsl), which the
// host packs into the same 8 bytes (hi = float(x), lo = float(x − hi)). vec2 and double have the
// same size and alignment (8) in std140 and std430, so every offset below holds for both.
#ifdef __cplusplus
#define HC_F64 double
#else
#ifndef HOLOCAST_FP64
#define HOLOCAST_FP64 1
#endif
#if HOLOCAST_FP64
#define HC_F64 double
#else
#define HC_F64 vec2
#endif
#endif

#define HC_WORKGROUP_X 8
#define HC_WORKGROUP_Y 8
#define HC_BVH_STACK 64
// The coherent kernel (hologram_coherent.comp): a workgroup owns a tile of HC_COHERENT_TILE^2
// samples and shares per direction a list of at most HC_COHERENT_CHUNK candidate triangles
// at a time (a longer list is walked in several chunks).
#define HC_COHERENT_TILE 8
#define HC_COHERENT_CHUNK 64
#define HC_NO_TEXTURE 0xFFFFFFFFu

// BVH node: count == 0 -> inner node with children first, first + 1; else leaf over
// primitives [first, first + count) of the reordered triangle arrays.
struct BvhNode {
  float minX, minY, minZ;
  uint first;
  float maxX, maxY, maxZ;
  uint count;
};

// Per-triangle data, in slot order (bvh.primIndex: slot k holds original triangle primIndex[k]).
// It is split by how often it changes in an animated scene (HologramPass::update):
//  - positions: a separate double buffer, 9 per slot (moving vertices);
//  - TriangleNormals: what moves with the vertices besides the positions;
//  - TriangleShading: what does not (texcoords, rest pose, material, phase id, original index),
//    re-uploaded only when the BVH is rebuilt and the slot order changes.
struct TriangleNormals {
  float n0x, n0y, n0z, n1x, n1y, n1z, n2x, n2y, n2z;  // vertex normals (unit) if flags & 1
  uint flags;  // cgh::TriangleFlags: 1 vertex normals, 2 texcoords
};

struct TriangleShading {
  float u0, v0, u1, v1, u2, v2;                      // texcoords if (TriangleNormals) flags & 2
  float r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z;  // rest-pose object-space positions
  uint material;
  uint phaseId;
  uint originalIndex;  // tie-break for equal t: the lower original index wins
};

// Material, with the baseColor texture baked into luminance texels (spec §3: luminance of
// factor x texture; bilinear filtering commutes with the linear luminance map).
struct MaterialGpu {
  float luminance;  // luminance of baseColorFactor (used when texelOffset == HC_NO_TEXTURE)
  uint texelOffset; // into the texel buffer, or HC_NO_TEXTURE
  uint width;
  uint height;
  uint wrapS;   // cgh::TextureWrap
  uint wrapT;
  uint nearest; // 1 = nearest texel, 0 = bilinear
  float emission;  // E of spec §3: emissiveStrength × luminance of emissiveFactor
};

struct LightGpu {
  uint type;         // 0 directional, 1 point, 2 spot
  float intensity;   // I_l (spec §3)
  float range;       // metres, 0 = unlimited
  // Spot: spec §3's cone factor clamp(cd·a + b, 0, 1)², evaluated as
  // clamp(((1 − cos θo) − (1 − cd))·a, 0, 1)²: coneScale = a, coneOuter = 1 − cos θo (formed in
  // double on the host).
  float coneScale;
  float x, y, z;     // directional: unit vector toward the light; point, spot: position
  float coneOuter;
  float dx, dy, dz;  // spot: unit vector it shines along
  float pad0;
};

// Uniform parameters of one hologram dispatch (std140-compatible: scalars only, in order of
// decreasing alignment within each group).
struct HologramParams {
  HC_F64 pitch;          // metres
  HC_F64 invWavelength;  // 1/λ, 1/metres
  HC_F64 weight;         // s² · Δθ² (spec §4, §6)
  HC_F64 phaseCell;      // metres
  HC_F64 boundsMinX, boundsMinY, boundsMinZ;  // scene bounds in the hologram frame
  HC_F64 boundsMaxX, boundsMaxY, boundsMaxZ;
  HC_F64 tMin;           // nearest accepted hit distance, metres
  HC_F64 nearLimit;      // a nearest hit closer than this (one wavelength) contributes nothing
  uint width, height;    // hologram samples
  uint fanN, stride;     // rays per axis of the full fan; stride s
  uint offsetA, offsetB; // stride offset (a, b)
  uint seed, lightCount;
  uint cull;             // 1: cast only rays whose direction can meet the scene bounds
  uint triangleCount;
  uint nodeCount;
  uint pad2;
  float ka, kd, ambient, pad1;
};

// Push constants of one dispatch over a tile (a band of rows) of the hologram.
struct TilePush {
  uint row0;        // first hologram row of this tile
  uint rows;        // rows in this tile
  uint loopBudget;  // loop iterations one invocation may spend in this dispatch
  uint dumpColumn;  // with the ray-dump variant: the column whose rays are recorded
};

// One ray of a sample, recorded by the ray-dump variant (holocast check-numerics): the ray's
// index k in the sample's strided fan order (n outer, m inner, no culling).
struct RayRecord {
  uint triangle;  // original index of the nearest hit, or 0xFFFFFFFF for a miss / evanescent
  uint wasCast;   // 1 if the ray was cast (not evanescent)
  HC_F64 t;       // hit distance, metres
  HC_F64 cycles;  // t/λ + φ/2π: the ray's phase in cycles, before reduction
};

#define HC_SAMPLE_RUNNING 0u
#define HC_SAMPLE_DONE 1u
#define HC_SAMPLE_TRUNCATED 2u
#define HC_SAMPLE_RESOLVED 3u  // done, and added to a DeviceField by hologram_resolve.comp

// The running state of one hologram sample. A sample's fan is walked in one fixed order (n
// outer, m inner) over as many dispatches as its loop budget needs; each dispatch resumes at
// nextRay and keeps adding to the same double sum, so the result does not depend on how the
// work was split (lavapipe ends any shader after 65535 loop iterations in all).
struct SampleAccum {
  HC_F64 re, im;
  HC_F64 errorRe, errorIm;  // Kahan compensation of the running sum (negated lost low bits)
  uint raysCast;
  uint raysHit;
  uint nextRay;   // index into the sample's (strided, culled) ray sequence
  uint status;    // HC_SAMPLE_*
  uint raysNear;  // nearest hits closer than nearLimit (dropped: docs/precision.md)
  uint exactFallbacks;  // coherent kernel: edge decisions the float filter left to the exact test
};

// Push constants of hologram_resolve.comp over one tile.
struct ResolvePush {
  uint firstSum;     // index of the tile's first sample in the bound range of the sum
  uint firstMean;    // ... and of the mean (the ranges start at aligned offsets)
  uint count;        // samples in the tile
  uint accumulated;  // sub-frames in the field's mean after this one
  uint reset;        // 1: this sub-frame starts the sum over
  uint pad0;
};

// What hologram_resolve.comp reports to the host. done and truncated are per pass; the ray
// counts (64-bit as lo/hi words) add up over the run.
struct ResolveStatus {
  uint done;       // samples of the tile finished (DONE or RESOLVED)
  uint truncated;  // nonzero: a sample was cut short by the driver
  uint castLo, castHi, hitLo, hitHi, nearLo, nearHi;
};

#ifdef __cplusplus
static_assert(sizeof(ResolvePush) == 24);
static_assert(sizeof(ResolveStatus) == 32);
static_assert(sizeof(BvhNode) == 32);
static_assert(sizeof(TriangleNormals) == 40);
static_assert(sizeof(TriangleShading) == 72);
static_assert(offsetof(TriangleShading, material) == 60);
static_assert(sizeof(MaterialGpu) == 32);
static_assert(sizeof(LightGpu) == 48);
static_assert(offsetof(HologramParams, width) == 96);
static_assert(offsetof(HologramParams, ka) == 144);
static_assert(sizeof(HologramParams) == 160);
static_assert(sizeof(SampleAccum) == 56);
static_assert(sizeof(TilePush) == 16);
static_assert(sizeof(RayRecord) == 24);
}  // namespace holocast::gpu
#endif

#endif
