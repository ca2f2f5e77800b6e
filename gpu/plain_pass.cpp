#include "holocast/gpu/plain_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "holocast/gpu/plain_types.h"
#include "holocast/gpu/shared_types.h"
#include "hologram_plain_comp.h"  // generated: hologram_plain_comp_spv
#include "holocast/cgh/error.h"

namespace holocast::gpu {

namespace {

// 0 params, 1 triangles, 2 normals, 3 shading, 4 materials, 5 texels, 6 lights, 7 directions,
// 8 samples (hologram_plain.comp).
constexpr uint32_t kBindings = 9;

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

}  // namespace

uint32_t PlainPass::loopBudget(const DeviceInfo& device) {
  // lavapipe ends a shader after 65535 loop iterations in all; every lane of this kernel runs
  // the same loops, so the count is one lane's. Other devices: the same, which bounds a dispatch.
  return device.type == "cpu" ? 40000u : 65536u;
}

PlainPass::PlainPass(VulkanContext& ctx, const cgh::SceneGeometry& g) : ctx_(ctx) {
  triangleCount_ = uint32_t(g.triangleCount());
  std::vector<PlainTriangle> triangles(triangleCount_);
  std::vector<TriangleNormals> normals(triangleCount_);
  std::vector<TriangleShading> shading(triangleCount_);
  for (uint32_t t = 0; t < triangleCount_; ++t) {
    const glm::dvec3 &a = g.position[3 * t], &b = g.position[3 * t + 1], &c = g.position[3 * t + 2];
    const glm::dvec3 e1 = b - a, e2 = c - a;
    triangles[t] = {float(a.x), float(a.y), float(a.z), float(e1.x), float(e1.y),
                    float(e1.z), float(e2.x), float(e2.y), float(e2.z), 0u};
    TriangleNormals& n = normals[t];
    float* nv = &n.n0x;
    TriangleShading& s = shading[t];
    float* uvs = &s.u0;
    float* rest = &s.r0x;
    for (int v = 0; v < 3; ++v) {
      for (int k = 0; k < 3; ++k) nv[3 * v + k] = g.normal[3 * t + v][k];
      for (int k = 0; k < 2; ++k) uvs[2 * v + k] = g.texcoord[3 * t + v][k];
      for (int k = 0; k < 3; ++k) rest[3 * v + k] = g.restPosition[3 * t + v][k];
    }
    n.flags = g.flags[t];
    s.material = g.material[t];
    s.phaseId = g.phaseId[t];
    s.originalIndex = t;
  }
  // Materials with their textures baked to luminance texels (as HologramPass does).
  std::vector<MaterialGpu> materials(g.materials.size());
  std::vector<float> texels;
  for (size_t m = 0; m < g.materials.size(); ++m) {
    const auto& src = g.materials[m];
    MaterialGpu& dst = materials[m];
    const glm::dvec3 factor(src.baseColorFactor);
    dst.luminance = float(luminance(factor));
    dst.emission = float(cgh::materialEmission(g, uint32_t(m)));
    dst.texelOffset = HC_NO_TEXTURE;
    const int t = src.baseColorTexture;
    if (t >= 0 && t < int(g.textures.size()) && g.textures[t].width > 0) {
      const cgh::Texture& tex = g.textures[t];
      dst.texelOffset = uint32_t(texels.size());
      dst.width = uint32_t(tex.width);
      dst.height = uint32_t(tex.height);
      dst.wrapS = uint32_t(tex.wrapS);
      dst.wrapT = uint32_t(tex.wrapT);
      dst.nearest = tex.nearest ? 1u : 0u;
      for (size_t p = 0; p < size_t(tex.width) * tex.height; ++p) {
        glm::dvec3 c(tex.linearRgb[3 * p], tex.linearRgb[3 * p + 1], tex.linearRgb[3 * p + 2]);
        texels.push_back(float(luminance(factor * c)));
      }
    }
  }
  std::vector<LightGpu> lights;
  for (const auto& l : g.lights) {
    LightGpu L{};
    L.type = uint32_t(l.type);
    L.intensity = float(l.intensity);
    L.range = float(l.range);
    const glm::dvec3 v = l.type == cgh::LightType::Directional ? l.towardLight : l.position;
    L.x = float(v.x);
    L.y = float(v.y);
    L.z = float(v.z);
    if (l.type == cgh::LightType::Spot) {
      L.coneScale = float(l.coneScale);
      // 1 − cos θo from b = −cos θo · a: cancels in double only, far below float's rounding.
      L.coneOuter = float(1.0 + l.coneOffset / l.coneScale);
      L.dx = float(l.direction.x);
      L.dy = float(l.direction.y);
      L.dz = float(l.direction.z);
    }
    lights.push_back(L);
  }
  lightCount_ = uint32_t(lights.size());
  triangles_ = uploadStorageBuffer(ctx, triangles.data(), triangles.size() * sizeof(PlainTriangle));
  normals_ = uploadStorageBuffer(ctx, normals.data(), normals.size() * sizeof(TriangleNormals));
  shading_ = uploadStorageBuffer(ctx, shading.data(), shading.size() * sizeof(TriangleShading));
  materials_ = uploadStorageBuffer(ctx, materials.data(), materials.size() * sizeof(MaterialGpu));
  texels_ = uploadStorageBuffer(ctx, texels.data(), texels.size() * sizeof(float));
  lights_ = uploadStorageBuffer(ctx, lights.data(), lights.size() * sizeof(LightGpu));
  const VkBool32 textures = sceneFeatures(g).textures ? VK_TRUE : VK_FALSE;
  const VkSpecializationMapEntry entry{0, 0, sizeof(VkBool32)};
  VkSpecializationInfo specialization{1, &entry, sizeof(textures), &textures};
  kernel_ = std::make_unique<ComputeKernel>(ctx, hologram_plain_comp_spv, sizeof(hologram_plain_comp_spv),
                                            kBindings, uint32_t(sizeof(PlainPush)), &specialization);
}

PlainPass::~PlainPass() { vkDeviceWaitIdle(ctx_.device()); }

GpuHologram PlainPass::compute(const cgh::HologramSettings& s, const cgh::Fan& fan,
                               const std::function<void(double)>& progress, size_t sampleLimit) {
  GpuHologram out;
  out.width = s.width;
  out.height = s.height;
  const size_t total = size_t(s.width) * size_t(s.height);
  out.field.assign(total, {0.0f, 0.0f});
  const size_t samples = sampleLimit > 0 ? std::min(sampleLimit, total) : total;

  // The strided fan, n outer, m inner (spec §2, §6): one direction per ray, w = 0 if evanescent.
  std::vector<float> directions;
  uint64_t castPerSample = 0;
  for (int n = s.offsetB; n < fan.n; n += s.stride)
    for (int m = s.offsetA; m < fan.n; m += s.stride) {
      const double sx = fan.sines[size_t(m)], sy = fan.sines[size_t(n)];
      const double q = 1.0 - sx * sx - sy * sy;
      const bool cast = q > 0.0;
      castPerSample += cast ? 1 : 0;
      directions.insert(directions.end(),
                        {float(sx), float(sy), cast ? float(-std::sqrt(q)) : 0.0f, cast ? 1.0f : 0.0f});
    }
  const uint32_t rayCount = uint32_t(directions.size() / 4);
  if (triangleCount_ == 0 || samples == 0) {
    out.raysCast = castPerSample * samples;
    if (progress) progress(1.0);
    return out;
  }

  PlainParams params{};
  params.pitch = float(s.pitch);
  params.invWavelength = float(1.0 / s.wavelength);
  params.tMin = float(s.tMin);
  params.nearLimit = float(s.wavelength);
  params.phaseCell = float(fan.phaseCell);
  params.ka = float(s.ka);
  params.kd = float(s.kd);
  params.ambient = float(s.ambient);
  params.width = uint32_t(s.width);
  params.height = uint32_t(s.height);
  params.triangleCount = triangleCount_;
  params.lightCount = lightCount_;
  params.seed = s.seed;
  params.phaseLattice = s.phaseField == cgh::PhaseField::Lattice ? 1u : 0u;
  params.rayCount = rayCount;
  Buffer paramsBuffer = uploadStorageBuffer(ctx_, &params, sizeof(params));
  Buffer directionsBuffer = uploadStorageBuffer(ctx_, directions.data(), directions.size() * sizeof(float));

  // Tiles of samples: within the storage-buffer range and the dispatch limit.
  const DeviceInfo& info = ctx_.info();
  size_t tileCap = size_t(std::min<uint64_t>(info.maxStorageBufferRange, 64u << 20) / sizeof(PlainSample));
  tileCap = std::min(tileCap, size_t(info.maxComputeWorkGroupCount[0]) * HC_PLAIN_WORKGROUP);
  const size_t tileSamples = std::min(tileCap, samples);
  const VkDeviceSize stateBytes = VkDeviceSize(tileSamples) * sizeof(PlainSample);
  Buffer state(ctx_, stateBytes,
               VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                   VK_BUFFER_USAGE_TRANSFER_DST_BIT,
               false);
  Buffer readback(ctx_, stateBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  kernel_->bind({{paramsBuffer.handle(), 0, VK_WHOLE_SIZE},
                 {triangles_.handle(), 0, VK_WHOLE_SIZE},
                 {normals_.handle(), 0, VK_WHOLE_SIZE},
                 {shading_.handle(), 0, VK_WHOLE_SIZE},
                 {materials_.handle(), 0, VK_WHOLE_SIZE},
                 {texels_.handle(), 0, VK_WHOLE_SIZE},
                 {lights_.handle(), 0, VK_WHOLE_SIZE},
                 {directionsBuffer.handle(), 0, VK_WHOLE_SIZE},
                 {state.handle(), 0, VK_WHOLE_SIZE}});

  // Chunks of (rays, triangles) per dispatch under the loop budget: a ray costs one iteration
  // per triangle, plus its own and the shading's light loop.
  const uint32_t budget = budgetOverride_ > 0 ? std::max(budgetOverride_, lightCount_ + 8u) : loopBudget(info);
  const uint32_t perRay = triangleCount_ + lightCount_ + 2u;
  struct Chunk {
    uint32_t ray0, ray1, tri0, tri1;
  };
  std::vector<Chunk> chunks;
  if (perRay <= budget) {
    const uint32_t rays = budget / perRay;
    for (uint32_t r = 0; r < rayCount; r += rays) chunks.push_back({r, std::min(rayCount, r + rays), 0, triangleCount_});
  } else {
    const uint32_t tris = budget - lightCount_ - 2u;
    for (uint32_t r = 0; r < rayCount; ++r)
      for (uint32_t t = 0; t < triangleCount_; t += tris)
        chunks.push_back({r, r + 1, t, std::min(triangleCount_, t + tris)});
  }

  const double weight = fan.weight;
  size_t doneDispatches = 0;
  const size_t tiles = (samples + tileSamples - 1) / tileSamples;
  const size_t totalDispatches = tiles * chunks.size();
  // Dispatches per submission: about 1e10 loop iterations (lanes times iterations) each, enough
  // to amortise a submission, few enough for progress (a fraction of a second on a GPU).
  const size_t perSubmit = std::max<size_t>(1, size_t(1e10 / (double(tileSamples) * budget)));
  for (size_t first = 0; first < samples; first += tileSamples) {
    const uint32_t count = uint32_t(std::min(tileSamples, samples - first));
    for (size_t c = 0; c < chunks.size(); c += perSubmit) {
      const size_t end = std::min(chunks.size(), c + perSubmit);
      ctx_.submitAndWait([&](VkCommandBuffer cmd) {
        if (c == 0) {
          vkCmdFillBuffer(cmd, state.handle(), 0, VkDeviceSize(count) * sizeof(PlainSample), 0);
          recordBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
        }
        for (size_t k = c; k < end; ++k) {
          const PlainPush push{uint32_t(first), count, chunks[k].ray0, chunks[k].ray1,
                               chunks[k].tri0, chunks[k].tri1, 0u, 0u};
          kernel_->record(cmd, &push, (count + HC_PLAIN_WORKGROUP - 1) / HC_PLAIN_WORKGROUP);
          recordBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                            VK_ACCESS_TRANSFER_READ_BIT);
        }
        if (end == chunks.size()) {
          VkBufferCopy region{0, 0, VkDeviceSize(count) * sizeof(PlainSample)};
          vkCmdCopyBuffer(cmd, state.handle(), readback.handle(), 1, &region);
          recordBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
        }
      });
      doneDispatches += end - c;
      out.dispatches += int(end - c);
      if (progress) progress(double(doneDispatches) / double(totalDispatches));
    }
    const auto* st = static_cast<const PlainSample*>(readback.mapped());
    for (uint32_t k = 0; k < count; ++k) {
      out.field[first + k] = {float(weight * st[k].re), float(weight * st[k].im)};
      out.raysHit += st[k].raysHit;
      out.raysNear += st[k].raysNear;
    }
    ++out.tiles;
  }
  out.raysCast = castPerSample * samples;
  return out;
}

}  // namespace holocast::gpu
