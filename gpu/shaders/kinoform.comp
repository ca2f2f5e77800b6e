// spec §7 kinoform encoding on the device: g = round(256 · wrap(arg H) / 2π) mod 256, H = 0 -> 0
// (and a NaN or infinite component -> 0), bit for bit as cgh::encodeKinoform on the host.
//
// No atan: the level is decided exactly (gpu/shaders/kinoform_level.glsl, shared with
// slm_encode.comp).
//
// Two passes (kPass, a specialization constant), because a CPU device such as lavapipe runs both
// sides of a divergent branch: pass 0 decides every sample it can from a float estimate with a
// known error bound (below) and lists the words (4 samples) it could not; pass 1, dispatched after
// it with a fixed grid, decides the listed words exactly. A GPU does little of pass 1 either way.
//
// Bindings: 0 the field (complex64: re, im floats; row-major), 1 the output (4 levels per uint,
// sample 4k + n in bits 8n..8n+7), 2 the pending list (a count, then word indices; cleared by the
// host before pass 0). Push constants: the sample count and the workgroups along x (a 2-D
// dispatch for large fields). Pass 0: one invocation per uint; pass 1: a grid-stride loop.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x = 64) in;
layout(constant_id = 0) const uint kPass = 0u;

layout(std430, binding = 0) readonly buffer Field { uint fieldBits[]; };
layout(std430, binding = 1) writeonly buffer Levels { uint levels[]; };
layout(std430, binding = 2) buffer Pending { uint count; uint words[]; } pending;
layout(push_constant) uniform Push { uint samples; uint groupsX; } pc;

#include "gpu/shaders/kinoform_level.glsl"

// Pass 0: the level from a float estimate whose error is known (below 2e-5 of a level: octant
// and π/8 reductions, then atan's Taylor series to t^13 with |t| <= tan(π/8), in float with
// correctly rounded + and *, and a division of 2.5 ulp). A position more than 1e-3 of a level
// from the nearest boundary decides the level on its own; false leaves the sample to pass 1.
// Decided here without the series, as pass 1 would: a NaN or infinite component or H = 0 -> 0;
// a ratio of the components below 1e-30 (a zero component included) -> the axis, count 0 or
// 64, far from any boundary. Subnormal components go to pass 1 (a GPU may flush them).
bool fastLevel(uint reBits, uint imBits, out uint l) {
  l = 0u;
  bool finite = (reBits & 0x7f800000u) != 0x7f800000u && (imBits & 0x7f800000u) != 0x7f800000u;
  bool zero = (reBits & 0x7fffffffu) == 0u && (imBits & 0x7fffffffu) == 0u;
  if (!finite || zero) return true;
  bool subnormal = ((reBits & 0x7f800000u) == 0u && (reBits & 0x7fffffu) != 0u) ||
                   ((imBits & 0x7f800000u) == 0u && (imBits & 0x7fffffu) != 0u);
  if (subnormal) return false;
  float fa = abs(uintBitsToFloat(reBits)), fb = abs(uintBitsToFloat(imBits));
  float big = max(fa, fb), small = min(fa, fb);
  if (small <= 1e-30 * big) {
    l = quadrantLevel(reBits, imBits, fb > fa ? 64u : 0u);
    return true;
  }
  float t = small / big;  // in (1e-30, 1]: the octant's tangent
  float base = 0.0;
  if (t > 0.41421356) {  // atan(t) = π/4 + atan((t - 1)/(t + 1))
    t = (t - 1.0) / (t + 1.0);
    base = 0.78539816;
  }
  float t2 = t * t;
  float series = t * (1.0 + t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0 +
                 t2 * (-1.0 / 11.0 + t2 * (1.0 / 13.0)))))));
  float octant = base + series;  // atan(small / big) in [0, π/4]
  float angle = fb > fa ? 1.57079633 - octant : octant;
  float position = angle * (128.0 / 3.14159265) + 0.5;  // boundaries at the integers
  if (abs(position - floor(position + 0.5)) <= 1e-3) return false;
  l = quadrantLevel(reBits, imBits, uint(clamp(floor(position), 0.0, 64.0)));
  return true;
}


uint exactWord(uint word) {
  uint packed = 0u;
  for (uint n = 0u; n < 4u; ++n) {
    uint k = word * 4u + n;
    if (k < pc.samples) packed |= exactLevel(fieldBits[2u * k], fieldBits[2u * k + 1u]) << (8u * n);
  }
  return packed;
}

void main() {
  if (kPass == 0u) {
    uint word = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * pc.groupsX * 64u;
    uint first = word * 4u;
    if (first >= pc.samples) return;
    uint packed = 0u;
    bool decided = true;
    for (uint n = 0u; n < 4u; ++n) {
      uint k = first + n;
      uint l = 0u;
      if (k < pc.samples) {
        decided = fastLevel(fieldBits[2u * k], fieldBits[2u * k + 1u], l) && decided;
        packed |= l << (8u * n);
      }
    }
    if (decided) levels[word] = packed;
    else pending.words[atomicAdd(pending.count, 1u)] = word;
  } else {
    uint stride = gl_NumWorkGroups.x * 64u;
    for (uint i = gl_GlobalInvocationID.x; i < pending.count; i += stride)
      levels[pending.words[i]] = exactWord(pending.words[i]);
  }
}
