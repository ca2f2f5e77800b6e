// Structs shared by C++ and GLSL for the plain seed-method kernel (gpu/shaders/hologram_plain.comp,
// gpu/plain_pass.h). Scalars only, so std430 lays them out as C++ does. Units: SI.
#ifndef HOLOCAST_GPU_PLAIN_TYPES_H
#define HOLOCAST_GPU_PLAIN_TYPES_H

#ifdef __cplusplus
#include <cstdint>
namespace holocast::gpu {
using uint = uint32_t;
#endif

#define HC_PLAIN_WORKGROUP 64
#define HC_PLAIN_NO_HIT 0xFFFFFFFFu

// One triangle for the float Möller–Trumbore test: v0 and the edges v1 − v0, v2 − v0 (formed in
// double on the host, then rounded), in the scene's original triangle order.
struct PlainTriangle {
  float v0x, v0y, v0z;
  float e1x, e1y, e1z;
  float e2x, e2y, e2z;
  uint pad0;
};

struct PlainParams {
  float pitch;          // metres
  float invWavelength;  // 1/λ, 1/metres
  float tMin;           // hits need t > tMin
  float nearLimit;      // a nearest hit closer than this (one wavelength) contributes nothing
  float phaseCell;      // metres
  float ka, kd, ambient;
  uint width, height;   // hologram samples
  uint triangleCount, lightCount;
  uint seed;
  uint phaseLattice;    // 1: spec §5 lattice, 0: --phase-field zero
  uint rayCount;        // rays of the strided fan (the direction table's length)
  uint pad0;
};

// One dispatch: samples [firstSample, firstSample + sampleCount) of the hologram (row-major),
// rays [ray0, ray1) of the strided fan, triangles [tri0, tri1). Either the triangle range is
// the whole scene, or the ray range is one ray (a ray's nearest hit then carries over dispatches
// in PlainSample::bestT/bestTri).
struct PlainPush {
  uint firstSample, sampleCount;
  uint ray0, ray1;
  uint tri0, tri1;
  uint pad0, pad1;
};

// The running state of one sample (float: this is the baseline, not the exact path).
struct PlainSample {
  float re, im;   // Σ A·exp(i·2π·cycles)/t, without the weight s²Δθ² (applied on the host)
  float bestT;    // nearest hit of the ray in progress
  uint bestTri;   // its triangle, or HC_PLAIN_NO_HIT
  float bestU, bestV;  // its barycentrics (weights of v1 and v2)
  uint raysHit;
  uint raysNear;  // nearest hits within nearLimit, dropped as in the exact kernels
};

#ifdef __cplusplus
static_assert(sizeof(PlainTriangle) == 40);
static_assert(sizeof(PlainParams) == 64);
static_assert(sizeof(PlainPush) == 32);
static_assert(sizeof(PlainSample) == 32);
}  // namespace holocast::gpu
#endif

#endif
