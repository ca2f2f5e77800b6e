// Resolves a tile of the hologram pass on the device (the streaming path: the field never
// crosses to the host). Per sample of the tile, after a hologram dispatch:
//   DONE      -> adds the sample's double sum to the DeviceField's running sum (or starts it over
//                with ResolvePush.reset), writes the mean sum / accumulated as complex64 (what
//                the encoders read), adds its ray counts and marks it RESOLVED (so a later pass
//                neither traces nor adds it again);
//   TRUNCATED -> flags the status (the host raises the error);
//   DONE or RESOLVED samples are counted, so the host knows when the tile is finished.
// Each sample is written by one invocation in a fixed order: frames are bit-identical run to run.
// Counts are reduced per workgroup, then added with one atomic per word (64-bit totals as two
// 32-bit words with a carry: a per-workgroup partial is below 2^32, see the host's check).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "gpu/shared_types.h"

layout(local_size_x = 64) in;

layout(std430, binding = 0) buffer Samples { SampleAccum samples[]; };
#if HOLOCAST_FP64
layout(std430, binding = 1) buffer Sum { dvec2 sum[]; };
#else
// Without shaderFloat64: the running sum as float-float pairs (re hi, re lo, im hi, im lo), the
// same 16 bytes per sample (gpu/shaders/float_float.glsl).
#include "gpu/shaders/float_float.glsl"
layout(std430, binding = 1) buffer Sum { vec4 sum[]; };
#endif
layout(std430, binding = 2) writeonly buffer Mean { vec2 mean[]; };
layout(std430, binding = 3) buffer Status { ResolveStatus status; };
layout(push_constant) uniform Push { ResolvePush pc; };

shared uint sDone[64], sCast[64], sHit[64], sNear[64];


void main() {
  uint k = gl_GlobalInvocationID.x;
  uint lane = gl_LocalInvocationID.x;
  uint done = 0u, casts = 0u, hit = 0u, nears = 0u;
  if (k < pc.count) {
    uint state = samples[k].status;
    if (state == HC_SAMPLE_TRUNCATED) atomicOr(status.truncated, 1u);
    if (state == HC_SAMPLE_DONE) {
#if HOLOCAST_FP64
      dvec2 value = dvec2(samples[k].re, samples[k].im);
      dvec2 s = pc.reset != 0u ? value : sum[pc.firstSum + k] + value;
      sum[pc.firstSum + k] = s;
      mean[pc.firstMean + k] = vec2(s / double(pc.accumulated));
#else
      vec2 re = samples[k].re, im = samples[k].im;
      if (pc.reset == 0u) {
        vec4 old = sum[pc.firstSum + k];
        re = ffAdd(old.xy, re);
        im = ffAdd(old.zw, im);
      }
      sum[pc.firstSum + k] = vec4(re, im);
      vec2 count = ffFromFloat(float(pc.accumulated));
      mean[pc.firstMean + k] = vec2(ffDiv(re, count).x, ffDiv(im, count).x);
#endif
      casts = samples[k].raysCast;
      hit = samples[k].raysHit;
      nears = samples[k].raysNear;
      samples[k].status = HC_SAMPLE_RESOLVED;
    }
    done = (state == HC_SAMPLE_DONE || state == HC_SAMPLE_RESOLVED) ? 1u : 0u;
  }
  sDone[lane] = done;
  sCast[lane] = casts;
  sHit[lane] = hit;
  sNear[lane] = nears;
  barrier();
  if (lane != 0u) return;
  uint d = 0u, c = 0u, h = 0u, n = 0u;
  for (uint l = 0u; l < 64u; ++l) {
    d += sDone[l];
    c += sCast[l];
    h += sHit[l];
    n += sNear[l];
  }
  if (d != 0u) atomicAdd(status.done, d);
  // Carry into the high word when the low word wraps (each add is below 2^32).
  if (c != 0u && atomicAdd(status.castLo, c) > 0xFFFFFFFFu - c) atomicAdd(status.castHi, 1u);
  if (h != 0u && atomicAdd(status.hitLo, h) > 0xFFFFFFFFu - h) atomicAdd(status.hitHi, 1u);
  if (n != 0u && atomicAdd(status.nearLo, n) > 0xFFFFFFFFu - n) atomicAdd(status.nearHi, 1u);
}
