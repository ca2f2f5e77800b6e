// The seed method written plainly: the bench's baseline (holocast bench --kernels), not an exact
// kernel. Zhang, Tan, Jin (2013) as a competent engineer would code it from the paper: one
// invocation per hologram sample, the strided fan of spec §2, and for every ray a float
// brute-force loop over all triangles (Möller–Trumbore, nearest hit, two-sided), no BVH, no
// culling; shading as spec §3, the wave of spec §4 with the phase formed in float
// (fract(t/λ) + φ/2π). Expect ‖ΔH‖/‖H‖ of a few per cent against the double reference: float
// t alone is off by ~1e-8 m at 150 mm, a few hundredths of a cycle (docs/precision.md).
// The host splits the rays (and, for large scenes, the triangles) over dispatches, so that no
// invocation runs more loop iterations than lavapipe allows (65535 in all).
#version 460
#extension GL_GOOGLE_include_directive : require

#include "gpu/shared_types.h"
#include "gpu/plain_types.h"

layout(local_size_x = HC_PLAIN_WORKGROUP) in;

// The one variant (as hologram.comp's): a scene without textures does not pay for the texture
// code, which lavapipe would otherwise run masked on every hit (integer modulo per lane).
layout(constant_id = 0) const bool kTextures = true;

layout(std430, set = 0, binding = 0) readonly buffer ParamsBlock { PlainParams P; };
layout(std430, set = 0, binding = 1) readonly buffer TrianglesBlock { PlainTriangle tris[]; };
layout(std430, set = 0, binding = 2) readonly buffer NormalsBlock { TriangleNormals triNormals[]; };
layout(std430, set = 0, binding = 3) readonly buffer ShadingBlock { TriangleShading shading[]; };
layout(std430, set = 0, binding = 4) readonly buffer MaterialsBlock { MaterialGpu materials[]; };
layout(std430, set = 0, binding = 5) readonly buffer TexelsBlock { float texels[]; };
layout(std430, set = 0, binding = 6) readonly buffer LightsBlock { LightGpu lights[]; };
layout(std430, set = 0, binding = 7) readonly buffer DirectionsBlock { vec4 directions[]; };
layout(std430, set = 0, binding = 8) buffer SamplesBlock { PlainSample samples[]; };

layout(push_constant) uniform PushBlock { PlainPush push; };

// spec §5: the phase lattice (the same hash as cgh/phase_field.h), cell index in float.
uint lowbias32(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

uint cellIndex(float p) { return uint(int(clamp(floor(p / P.phaseCell), -2147483648.0, 2147483520.0))); }

float phaseCycles(uint phaseId, vec3 rest) {
  uint h = lowbias32(P.seed ^ 0x9e3779b9u);
  h = lowbias32(h ^ phaseId);
  h = lowbias32(h ^ cellIndex(rest.x));
  h = lowbias32(h ^ cellIndex(rest.y));
  h = lowbias32(h ^ cellIndex(rest.z));
  return float(h >> 8) * (1.0 / 16777216.0);
}

// spec §3: base colour luminance, texture sampled bilinearly or nearest with its wrap modes.
int wrapIndex(int i, int size, uint mode) {
  if (mode == 1u) return clamp(i, 0, size - 1);
  if (mode == 2u) {
    int period = 2 * size;
    int k = ((i % period) + period) % period;
    return k < size ? k : period - 1 - k;
  }
  return ((i % size) + size) % size;
}

float texelAt(MaterialGpu m, int x, int y) { return texels[m.texelOffset + uint(y) * m.width + uint(x)]; }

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

// The wave of one ray that hit triangle `tri` at distance t (spec §3, §4), without ΔΩ·s².
vec2 contribution(uint tri, vec3 origin, vec3 d, float t, float u, float v) {
  vec3 b = vec3(1.0 - u - v, u, v);
  TriangleShading s = shading[tri];
  TriangleNormals tn = triNormals[tri];
  PlainTriangle g = tris[tri];
  vec3 normal = vec3(0.0);
  if ((tn.flags & 1u) != 0u)
    normal = b.x * vec3(tn.n0x, tn.n0y, tn.n0z) + b.y * vec3(tn.n1x, tn.n1y, tn.n1z) +
             b.z * vec3(tn.n2x, tn.n2y, tn.n2z);
  if (dot(normal, normal) == 0.0)
    normal = cross(vec3(g.e1x, g.e1y, g.e1z), vec3(g.e2x, g.e2y, g.e2z));
  float len = length(normal);
  normal = len > 0.0 ? normal / len : -d;
  if (dot(normal, d) > 0.0) normal = -normal;

  vec2 uv = vec2(0.0);
  if ((tn.flags & 2u) != 0u) uv = b.x * vec2(s.u0, s.v0) + b.y * vec2(s.u1, s.v1) + b.z * vec2(s.u2, s.v2);
  float rho = materialLuminance(s.material, uv);

  vec3 point = origin + t * d;
  float direct = 0.0;
  for (uint l = 0u; l < P.lightCount; ++l) {
    LightGpu light = lights[l];
    vec3 lv = vec3(light.x, light.y, light.z);
    if (light.type != 0u) {
      vec3 toLight = lv - point;
      float distance = length(toLight);
      if (distance == 0.0 || (light.range > 0.0 && distance > light.range)) continue;
      float received = light.intensity / (distance * distance);
      if (light.type == 2u) {  // a spot's cone factor
        float cd = -dot(vec3(light.dx, light.dy, light.dz), toLight / distance);
        float cone = clamp((cd - (1.0 - light.coneOuter)) * light.coneScale, 0.0, 1.0);
        received *= cone * cone;
      }
      direct += received * max(dot(toLight / distance, normal), 0.0);
    } else {
      direct += light.intensity * max(dot(lv, normal), 0.0);
    }
  }
  float emission = materials[s.material].emission;
  float amplitude = sqrt(max(rho * (P.ka * P.ambient + P.kd * direct) + emission, 0.0));

  float cycles = fract(t * P.invWavelength);
  if (P.phaseLattice != 0u) {
    vec3 rest = b.x * vec3(s.r0x, s.r0y, s.r0z) + b.y * vec3(s.r1x, s.r1y, s.r1z) +
                b.z * vec3(s.r2x, s.r2y, s.r2z);
    cycles += phaseCycles(s.phaseId, rest);
  }
  float phase = 6.28318530718 * fract(cycles);
  return (amplitude / t) * vec2(cos(phase), sin(phase));
}

void main() {
  uint local = gl_GlobalInvocationID.x;
  if (local >= push.sampleCount) return;
  uint sampleIndex = push.firstSample + local;
  uint i = sampleIndex % P.width, j = sampleIndex / P.width;
  vec3 origin = vec3((float(i) - 0.5 * float(P.width - 1u)) * P.pitch,
                     (0.5 * float(P.height - 1u) - float(j)) * P.pitch, 0.0);
  PlainSample st = samples[local];
  const bool lastTriangles = push.tri1 == P.triangleCount;
  for (uint k = push.ray0; k < push.ray1; ++k) {
    vec4 dw = directions[k];
    if (dw.w == 0.0) continue;  // evanescent (spec §2): not cast
    vec3 d = dw.xyz;
    if (push.tri0 == 0u) {
      st.bestT = 3.0e38;
      st.bestTri = HC_PLAIN_NO_HIT;
    }
    for (uint tri = push.tri0; tri < push.tri1; ++tri) {
      PlainTriangle g = tris[tri];
      vec3 e1 = vec3(g.e1x, g.e1y, g.e1z), e2 = vec3(g.e2x, g.e2y, g.e2z);
      vec3 p = cross(d, e2);
      float det = dot(e1, p);
      if (det == 0.0) continue;
      float inv = 1.0 / det;
      vec3 s = origin - vec3(g.v0x, g.v0y, g.v0z);
      float u = dot(s, p) * inv;
      if (u < 0.0 || u > 1.0) continue;
      vec3 q = cross(s, e1);
      float v = dot(d, q) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      float t = dot(e2, q) * inv;
      if (t > P.tMin && t < st.bestT) {  // strict: on a tie the lower index (met first) wins
        st.bestT = t;
        st.bestTri = tri;
        st.bestU = u;
        st.bestV = v;
      }
    }
    if (!lastTriangles || st.bestTri == HC_PLAIN_NO_HIT) continue;
    if (st.bestT < P.nearLimit) {
      ++st.raysNear;
      continue;
    }
    ++st.raysHit;
    vec2 c = contribution(st.bestTri, origin, d, st.bestT, st.bestU, st.bestV);
    st.re += c.x;
    st.im += c.y;
  }
  samples[local] = st;
}
