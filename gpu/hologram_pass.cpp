#include "holocast/gpu/hologram_pass.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "holocast/gpu/shared_types.h"
#include "hologram_coherent_comp.h"  // generated: hologram_coherent_comp_spv
#include "hologram_coherent_comp_ff.h"  // generated: the float-float variant
#include "hologram_comp.h"  // generated: hologram_comp_spv
#include "hologram_comp_ff.h"  // generated: the float-float variant
#include "hologram_resolve_comp.h"  // generated: hologram_resolve_comp_spv
#include "hologram_resolve_comp_ff.h"  // generated: the float-float variant
#include "holocast/cgh/error.h"

namespace holocast::gpu {

using cgh::Aabb;
using cgh::SceneGeometry;

namespace {

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// 0 params, 1 nodes, 2 positions, 3 shading, 4 materials, 5 texels, 6 lights, 7 sines,
// 8 accumulators, 9 ray dump, 10 normals (hologram.comp); the float-float variant also reads
// 11 the positions and 12 the sines (then the pitch and the cell) as the reference's doubles.
constexpr uint32_t kBindings = 13;

constexpr size_t kPositionBytes = 9 * sizeof(double);  // per triangle

// A double as the float-float pair (hi, lo) that the float-float shaders read in its 8 bytes
// (gpu/shared_types.h, HC_F64): hi = float(x), lo = float(x − hi). x − hi is exact in double, so
// the pair holds x to 2^-48 relative (48 of its 53 bits).
double packFloatFloat(double x) {
  const float pair[2] = {float(x), float(x - double(float(x)))};
  double packed;
  std::memcpy(&packed, pair, sizeof(packed));
  return packed;
}

double unpackFloatFloat(double packed) {
  float pair[2];
  std::memcpy(pair, &packed, sizeof(pair));
  return double(pair[0]) + double(pair[1]);
}

uint32_t slotTriangle(const cgh::Bvh& bvh, uint32_t k) {
  return bvh.primIndex.empty() ? k : bvh.primIndex[k];
}

// The per-triangle records of slot k (original triangle slotTriangle(bvh, k)).
// Packed as float-float pairs for the float-float variant (same 72 bytes per triangle).
void slotPositions(const SceneGeometry& g, uint32_t t, double out[9], bool floatFloat) {
  for (int v = 0; v < 3; ++v) {
    const glm::dvec3& p = g.position[3 * t + v];
    out[3 * v + 0] = p.x;
    out[3 * v + 1] = p.y;
    out[3 * v + 2] = p.z;
  }
  if (floatFloat)
    for (int k = 0; k < 9; ++k) out[k] = packFloatFloat(out[k]);
}

TriangleNormals slotNormals(const SceneGeometry& g, uint32_t t) {
  TriangleNormals n{};
  float* normals = &n.n0x;
  for (int v = 0; v < 3; ++v)
    for (int c = 0; c < 3; ++c) normals[3 * v + c] = g.normal[3 * t + v][c];
  n.flags = g.flags[t];
  return n;
}

TriangleShading slotShading(const SceneGeometry& g, uint32_t t) {
  TriangleShading s{};
  float* uvs = &s.u0;
  float* rest = &s.r0x;
  for (int v = 0; v < 3; ++v) {
    for (int c = 0; c < 2; ++c) uvs[2 * v + c] = g.texcoord[3 * t + v][c];
    for (int c = 0; c < 3; ++c) rest[3 * v + c] = g.restPosition[3 * t + v][c];
  }
  s.material = g.material[t];
  s.phaseId = g.phaseId[t];
  s.originalIndex = t;
  return s;
}

std::vector<LightGpu> gpuLights(const SceneGeometry& g) {
  std::vector<LightGpu> lights;
  for (const auto& l : g.lights) {
    LightGpu L{};
    L.type = uint32_t(l.type);
    L.intensity = float(l.intensity);
    L.range = float(l.range);
    glm::dvec3 v = l.type == cgh::LightType::Directional ? l.towardLight : l.position;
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
  return lights;
}

void checkDepth(const cgh::Bvh& bvh) {
  int depth = bvhDepth(bvh);
  if (depth >= HC_BVH_STACK)
    throw Error(ErrorKind::Device, "BVH depth " + std::to_string(depth) +
                                       " exceeds the shader's traversal stack (" +
                                       std::to_string(HC_BVH_STACK - 1) + ")");
}

[[noreturn]] void internal(const std::string& message) {
  throw Error(ErrorKind::Internal, "HologramPass::update: " + message);
}

}  // namespace

const char* kernelName(HologramKernel kernel) {
  switch (kernel) {
    case HologramKernel::PerRay: return "per-ray";
    case HologramKernel::Coherent: return "coherent";
    case HologramKernel::Plain: return "plain";
  }
  return "?";
}

const char* precisionName(KernelPrecision precision) {
  switch (precision) {
    case KernelPrecision::Float64: return "fp64";
    case KernelPrecision::FloatFloat: return "float-float";
    case KernelPrecision::Auto: return "auto";
  }
  return "?";
}

SceneFeatures sceneFeatures(const SceneGeometry& g) {
  SceneFeatures f;
  for (const auto& l : g.lights) {
    f.pointLights |= l.type == cgh::LightType::Point;
    f.spotLights |= l.type == cgh::LightType::Spot;
  }
  std::vector<bool> textured(g.materials.size(), false);
  for (size_t m = 0; m < g.materials.size(); ++m) {
    int t = g.materials[m].baseColorTexture;
    textured[m] = t >= 0 && t < int(g.textures.size()) && g.textures[t].width > 0;
    // Every material, used or not: the material table is uploaded once, with the pass.
    f.emission |= cgh::materialEmission(g, uint32_t(m)) != 0.0;
  }
  for (size_t t = 0; t < g.triangleCount(); ++t) {
    f.vertexNormals |= (g.flags[t] & cgh::kTriangleHasNormals) != 0;
    f.textures |= (g.flags[t] & cgh::kTriangleHasTexcoords) && textured[g.material[t]];
  }
  return f;
}

// The BVH's nodes go to the device as they are: gpu::BvhNode (std430, shared with the shaders)
// must lay out as cgh::BvhNode does.
static_assert(HC_BVH_STACK == cgh::kBvhStack);
static_assert(sizeof(BvhNode) == sizeof(cgh::BvhNode) && offsetof(BvhNode, first) == offsetof(cgh::BvhNode, first) &&
              offsetof(BvhNode, maxX) == offsetof(cgh::BvhNode, maxX) &&
              offsetof(BvhNode, count) == offsetof(cgh::BvhNode, count));

int bvhDepth(const cgh::Bvh& bvh) {
  if (bvh.nodes.empty()) return 0;
  // Parents precede children, so depths are one forward pass.
  std::vector<int> depth(bvh.nodes.size(), 1);
  int deepest = 1;
  for (size_t n = 0; n < bvh.nodes.size(); ++n) {
    const cgh::BvhNode& node = bvh.nodes[n];
    if (node.count == 0 && node.first + 1 < bvh.nodes.size()) {
      depth[node.first] = depth[node.first + 1] = depth[n] + 1;
      deepest = std::max(deepest, depth[n] + 1);
    }
  }
  return deepest;
}

HologramPass::HologramPass(VulkanContext& ctx, const SceneGeometry& g, const cgh::Bvh& bvh,
                           HologramKernel kernel, KernelPrecision precision)
    : ctx_(ctx), features_(sceneFeatures(g)), bounds_(g.bounds) {
  setKernel(kernel);
  if (precision == KernelPrecision::Float64 && !ctx.info().float64)
    throw Error(ErrorKind::Device, "device '" + ctx.info().name + "' is used without shaderFloat64" +
                                       (ctx.info().shaderFloat64 ? " (HOLOCAST_NO_FP64)" : "") +
                                       ": the fp64 hologram kernels cannot run on it");
  floatFloat_ = precision == KernelPrecision::FloatFloat ||
                (precision == KernelPrecision::Auto && !ctx.info().float64);
  triangleCount_ = uint32_t(g.triangleCount());
  nodeCount_ = uint32_t(bvh.nodes.size());
  checkDepth(bvh);
  primIndex_ = bvh.primIndex;

  // Triangles in leaf order, so a leaf is a contiguous range.
  std::vector<double> positions(size_t(triangleCount_) * 9);
  std::vector<TriangleNormals> normals(triangleCount_);
  std::vector<TriangleShading> shading(triangleCount_);
  for (uint32_t k = 0; k < triangleCount_; ++k) {
    uint32_t t = slotTriangle(bvh, k);
    slotPositions(g, t, &positions[9 * size_t(k)], floatFloat_);
    normals[k] = slotNormals(g, t);
    shading[k] = slotShading(g, t);
  }

  // Materials, with textures baked to luminance of factor x texel (linear RGB).
  std::vector<MaterialGpu> materials(g.materials.size());
  std::vector<float> texels;
  for (size_t m = 0; m < g.materials.size(); ++m) {
    const auto& src = g.materials[m];
    MaterialGpu& dst = materials[m];
    glm::dvec3 factor(src.baseColorFactor);
    dst.luminance = float(luminance(factor));
    dst.emission = float(cgh::materialEmission(g, uint32_t(m)));
    dst.texelOffset = HC_NO_TEXTURE;
    int t = src.baseColorTexture;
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
  std::vector<LightGpu> lights = gpuLights(g);
  lightCount_ = uint32_t(lights.size());

  // Each buffer is bound whole: all of them are checked against the device's limits first.
  const std::pair<const char*, size_t> buffers[] = {
      {"the scene's BVH nodes", bvh.nodes.size() * sizeof(BvhNode)},
      {"the scene's triangles", positions.size() * sizeof(double)},
      {"the scene's normals", normals.size() * sizeof(TriangleNormals)},
      {"the scene's shading", shading.size() * sizeof(TriangleShading)},
      {"the scene's textures", texels.size() * sizeof(float)}};
  for (const auto& [what, bytes] : buffers) requireStorageBuffer(ctx.info(), bytes, what);
  auto upload = [&](Buffer& dst, const void* data, size_t bytes) {
    dst = uploadStorageBuffer(ctx, data, bytes);
    bytesUploaded_ += bytes;
  };
  upload(nodes_, bvh.nodes.data(), bvh.nodes.size() * sizeof(BvhNode));
  upload(positions_, positions.data(), positions.size() * sizeof(double));
  if (floatFloat_) {  // the same positions as doubles, for the exact phase-cell fallback
    for (uint32_t k = 0; k < triangleCount_; ++k)
      slotPositions(g, slotTriangle(bvh, k), &positions[9 * size_t(k)], false);
    upload(exactPositions_, positions.data(), positions.size() * sizeof(double));
  }
  upload(normals_, normals.data(), normals.size() * sizeof(TriangleNormals));
  upload(shading_, shading.data(), shading.size() * sizeof(TriangleShading));
  upload(materials_, materials.data(), materials.size() * sizeof(MaterialGpu));
  upload(texels_, texels.data(), texels.size() * sizeof(float));
  upload(lights_, lights.data(), lights.size() * sizeof(LightGpu));

  VkDevice dev = ctx.device();

  VkDescriptorSetLayoutBinding bindings[kBindings]{};
  for (uint32_t b = 0; b < kBindings; ++b) {
    bindings[b].binding = b;
    bindings[b].descriptorType =
        b == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[b].descriptorCount = 1;
    bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo dslci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dslci.bindingCount = kBindings;
  dslci.pBindings = bindings;
  HC_VK_CHECK(vkCreateDescriptorSetLayout(dev, &dslci, nullptr, &setLayout_));
  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(TilePush)};
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &setLayout_;
  plci.pushConstantRangeCount = 1;
  plci.pPushConstantRanges = &push;
  HC_VK_CHECK(vkCreatePipelineLayout(dev, &plci, nullptr, &pipelineLayout_));
  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
                                   {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kBindings - 1}};
  VkDescriptorPoolCreateInfo dpci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpci.maxSets = 1;
  dpci.poolSizeCount = 2;
  dpci.pPoolSizes = sizes;
  HC_VK_CHECK(vkCreateDescriptorPool(dev, &dpci, nullptr, &pool_));
  VkDescriptorSetAllocateInfo dsai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dsai.descriptorPool = pool_;
  dsai.descriptorSetCount = 1;
  dsai.pSetLayouts = &setLayout_;
  HC_VK_CHECK(vkAllocateDescriptorSets(dev, &dsai, &set_));
}

HologramPass::~HologramPass() {
  VkDevice dev = ctx_.device();
  vkDeviceWaitIdle(dev);
  destroyPipelines();
  if (pool_) vkDestroyDescriptorPool(dev, pool_, nullptr);
  if (pipelineLayout_) vkDestroyPipelineLayout(dev, pipelineLayout_, nullptr);
  if (setLayout_) vkDestroyDescriptorSetLayout(dev, setLayout_, nullptr);
  if (module_) vkDestroyShaderModule(dev, module_, nullptr);
  if (coherentModule_) vkDestroyShaderModule(dev, coherentModule_, nullptr);
}

void HologramPass::setKernel(HologramKernel kernel) {
  if (kernel == HologramKernel::Plain)
    throw Error(ErrorKind::Usage, "--kernel plain: the plain seed-method kernel is not part of "
                                  "this hologram pass");
  kernel_ = kernel;
}

VkShaderModule HologramPass::module(HologramKernel kernel) {
  const bool coherent = kernel == HologramKernel::Coherent;
  VkShaderModule& m = coherent ? coherentModule_ : module_;
  if (m) return m;
  VkShaderModuleCreateInfo smci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  if (floatFloat_) {
    smci.codeSize = coherent ? sizeof(hologram_coherent_comp_ff_spv) : sizeof(hologram_comp_ff_spv);
    smci.pCode = coherent ? hologram_coherent_comp_ff_spv : hologram_comp_ff_spv;
  } else {
    smci.codeSize = coherent ? sizeof(hologram_coherent_comp_spv) : sizeof(hologram_comp_spv);
    smci.pCode = coherent ? hologram_coherent_comp_spv : hologram_comp_spv;
  }
  HC_VK_CHECK(vkCreateShaderModule(ctx_.device(), &smci, nullptr, &m));
  return m;
}

void HologramPass::destroyPipelines() {
  for (auto& [key, p] : pipelines_) vkDestroyPipeline(ctx_.device(), p, nullptr);
  pipelines_.clear();
}

UploadStats HologramPass::update(const SceneGeometry& g, const cgh::Bvh& bvh,
                                 const GeometryChange& change) {
  const size_t n = g.triangleCount();
  if (n != triangleCount_)
    internal("the geometry has " + std::to_string(n) + " triangles, the pass was built for " +
             std::to_string(triangleCount_));
  if (!change.any()) return {};

  const bool topology = change.topology;
  const bool positions = change.positions || topology;
  const bool normals = change.normals || topology;
  const bool nodes = change.nodes || topology;

  // Preconditions first: a refused update leaves the pass as it was.
  if (positions && g.position.size() != 3 * n) internal("position array size");
  if (normals && (g.normal.size() != 3 * n || g.flags.size() != n))
    internal("normal/flags array size");
  if (topology &&
      (g.texcoord.size() != 3 * n || g.restPosition.size() != 3 * n || g.phaseId.size() != n))
    internal("texcoord/restPosition/phaseId array size");
  if (positions || normals || nodes) {
    if (!bvh.primIndex.empty() && bvh.primIndex.size() != n)
      internal("bvh.primIndex has " + std::to_string(bvh.primIndex.size()) + " entries for " +
               std::to_string(n) + " triangles");
    if (topology) {
      if (bvh.nodes.empty()) internal("the BVH has no nodes");
      for (uint32_t t : bvh.primIndex)
        if (t >= n) internal("bvh.primIndex entry " + std::to_string(t) + " out of range");
      checkDepth(bvh);
    } else {
      if (bvh.primIndex != primIndex_)
        internal("bvh.primIndex differs from the uploaded slot order (a rebuilt BVH needs "
                 "GeometryChange::topology)");
      if (nodes && bvh.nodes.size() != nodeCount_)
        internal("the BVH has " + std::to_string(bvh.nodes.size()) + " nodes, the pass " +
                 std::to_string(nodeCount_) + " (a rebuilt BVH needs GeometryChange::topology)");
    }
  }
  // Features only widen (see the header): normals bring the flags, lights the light types.
  SceneFeatures features = features_;
  if (normals) {
    const SceneFeatures need = sceneFeatures(g);
    features.vertexNormals |= need.vertexNormals;
    features.textures |= need.textures;
  }
  if (change.lights)
    for (const auto& l : g.lights) {
      features.pointLights |= l.type == cgh::LightType::Point;
      features.spotLights |= l.type == cgh::LightType::Spot;
    }

  // The staging layout: each changed buffer's data at a 16-byte aligned offset.
  struct Part {
    Buffer* target;
    size_t bytes;
    VkDeviceSize offset = 0;
  };
  std::vector<Part> parts;
  if (positions) parts.push_back({&positions_, n * kPositionBytes});
  if (positions && floatFloat_) parts.push_back({&exactPositions_, n * kPositionBytes});
  if (normals) parts.push_back({&normals_, n * sizeof(TriangleNormals)});
  if (topology) parts.push_back({&shading_, n * sizeof(TriangleShading)});
  if (nodes) parts.push_back({&nodes_, bvh.nodes.size() * sizeof(BvhNode)});
  std::vector<LightGpu> lights;
  if (change.lights) {
    lights = gpuLights(g);
    parts.push_back({&lights_, lights.size() * sizeof(LightGpu)});
  }
  VkDeviceSize total = 0;
  for (Part& p : parts) {
    p.offset = total;
    total += (VkDeviceSize(p.bytes) + 15) & ~VkDeviceSize(15);
  }

  UploadStats stats;
  if (total > 0) {
    if (staging_.size() < total) {
      VkDeviceSize size = std::max<VkDeviceSize>(total, staging_.size() + staging_.size() / 2);
      staging_ = Buffer();  // free the old one first
      staging_ = Buffer(ctx_, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    }
    auto* base = static_cast<unsigned char*>(staging_.mapped());
    for (const Part& p : parts) {
      unsigned char* dst = base + p.offset;
      if (p.target == &positions_ || p.target == &exactPositions_) {
        const bool packed = floatFloat_ && p.target == &positions_;
        for (uint32_t k = 0; k < n; ++k) {
          double record[9];
          slotPositions(g, slotTriangle(bvh, k), record, packed);
          std::memcpy(dst + k * kPositionBytes, record, kPositionBytes);
        }
      } else if (p.target == &normals_) {
        for (uint32_t k = 0; k < n; ++k) {
          TriangleNormals record = slotNormals(g, slotTriangle(bvh, k));
          std::memcpy(dst + k * sizeof(record), &record, sizeof(record));
        }
      } else if (p.target == &shading_) {
        for (uint32_t k = 0; k < n; ++k) {
          TriangleShading record = slotShading(g, slotTriangle(bvh, k));
          std::memcpy(dst + k * sizeof(record), &record, sizeof(record));
        }
      } else if (p.target == &nodes_) {
        if (p.bytes) std::memcpy(dst, bvh.nodes.data(), p.bytes);
      } else if (p.bytes) {
        std::memcpy(dst, lights.data(), p.bytes);
      }
      // A device buffer is reallocated only when the data outgrew it (16-byte padded, never
      // empty, as uploadStorageBuffer makes them); its old contents are all replaced anyway, and
      // run() writes the descriptor set on every call, so it binds the new handle.
      const VkDeviceSize padded = std::max<VkDeviceSize>(16, (p.bytes + 15) & ~VkDeviceSize(15));
      if (p.target->size() < padded) {
        *p.target = Buffer();
        *p.target = Buffer(ctx_, padded,
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                           false);
      }
      if (p.bytes) {
        stats.bytes += p.bytes;
        ++stats.buffers;
      }
    }
    if (stats.bytes > 0)
      ctx_.submitAndWait([&](VkCommandBuffer cmd) {
        for (const Part& p : parts) {
          if (!p.bytes) continue;
          VkBufferCopy region{p.offset, 0, p.bytes};
          vkCmdCopyBuffer(cmd, staging_.handle(), p.target->handle(), 1, &region);
        }
        // The copies before any later dispatch's reads (a later submission on this queue).
        VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier, 0, nullptr, 0,
                             nullptr);
      });
  }

  if (positions) bounds_ = g.bounds;
  if (topology) primIndex_ = bvh.primIndex;
  if (nodes) nodeCount_ = uint32_t(bvh.nodes.size());
  if (change.lights) lightCount_ = uint32_t(lights.size());
  if (features != features_) {
    features_ = features;
    destroyPipelines();  // nothing is in flight: every submission was waited for
  }
  bytesUploaded_ += stats.bytes;
  return stats;
}

VkPipeline HologramPass::pipeline(bool phaseLattice, bool rayDump, bool cellSource) {
  const int key = (phaseLattice ? 1 : 0) | (rayDump ? 2 : 0) | (cellSource ? 4 : 0) |
                  (kernel_ == HologramKernel::Coherent ? 8 : 0);
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return it->second;
  // The constant_ids of gpu/shaders/hologram_common.glsl, in order.
  VkBool32 values[8] = {features_.textures, features_.pointLights, phaseLattice,
                        features_.vertexNormals, rayDump, cellSource,
                        features_.spotLights, features_.emission};
  VkSpecializationMapEntry entries[8];
  for (uint32_t k = 0; k < 8; ++k)
    entries[k] = {k, uint32_t(k * sizeof(VkBool32)), sizeof(VkBool32)};
  VkSpecializationInfo spec{8, entries, sizeof(values), values};
  VkComputePipelineCreateInfo cpci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cpci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  cpci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cpci.stage.module = module(kernel_);
  cpci.stage.pName = "main";
  cpci.stage.pSpecializationInfo = &spec;
  cpci.layout = pipelineLayout_;
  VkPipeline p;
  HC_VK_CHECK(vkCreateComputePipelines(ctx_.device(), VK_NULL_HANDLE, 1, &cpci, nullptr, &p));
  pipelines_[key] = p;
  return p;
}

GpuHologram HologramPass::accumulate(const cgh::HologramSettings& s, const cgh::Fan& fan,
                                     DeviceField& field, bool reset, int maxTileRows) {
  if (field.width() != s.width || field.height() != s.height || field.ctx_ != &ctx_)
    throw Error(ErrorKind::Internal, "HologramPass::accumulate: the field is " +
                                         std::to_string(field.width()) + "x" +
                                         std::to_string(field.height()) + " (or of another device), the settings " +
                                         std::to_string(s.width) + "x" + std::to_string(s.height));
  const bool restart = reset || field.accumulated_ == 0;
  GpuHologram h = run(s, fan, {}, maxTileRows, nullptr, &field, restart);
  field.accumulated_ = restart ? 1 : field.accumulated_ + 1;
  return h;
}

GpuHologram HologramPass::compute(const cgh::HologramSettings& s, const cgh::Fan& fan,
                                  const std::function<void(double)>& progress, int maxTileRows) {
  return run(s, fan, progress, maxTileRows, nullptr);
}

std::vector<cgh::RayRecord> HologramPass::traceSample(const cgh::HologramSettings& s,
                                                 const cgh::Fan& fan, int i, int j) {
  if (i < 0 || j < 0 || i >= s.width || j >= s.height)
    throw Error(ErrorKind::Usage, "traceSample: sample outside the hologram");
  std::vector<cgh::RayRecord> records;
  Dump dump{i, j, &records};
  run(s, fan, {}, 1, &dump);
  return records;
}

GpuHologram HologramPass::run(const cgh::HologramSettings& s, const cgh::Fan& fan,
                              const std::function<void(double)>& progress, int maxTileRows,
                              const Dump* dump, DeviceField* resident, bool reset) {
  GpuHologram out;
  out.width = s.width;
  out.height = s.height;
  if (!resident) out.field.assign(size_t(s.width) * s.height, {0.0f, 0.0f});
  if (triangleCount_ == 0) {  // nothing to hit: no ray can contribute
    if (resident)  // every sub-frame is zero, so are the sum and the mean
      ctx_.submitAndWait([&](VkCommandBuffer cmd) {
        vkCmdFillBuffer(cmd, resident->sum_.handle(), 0, VK_WHOLE_SIZE, 0);
        vkCmdFillBuffer(cmd, resident->mean_.handle(), 0, VK_WHOLE_SIZE, 0);
        recordBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
      });
    if (progress) progress(1.0);
    return out;
  }

  // The reals as the variant reads them: doubles, or float-float pairs in their 8 bytes.
  auto real = [&](double x) { return floatFloat_ ? packFloatFloat(x) : x; };
  HologramParams params{};
  params.pitch = real(s.pitch);
  params.invWavelength = real(1.0 / s.wavelength);
  params.weight = real(fan.weight);
  params.phaseCell = real(fan.phaseCell);
  params.boundsMinX = real(bounds_.min.x);
  params.boundsMinY = real(bounds_.min.y);
  params.boundsMinZ = real(bounds_.min.z);
  params.boundsMaxX = real(bounds_.max.x);
  params.boundsMaxY = real(bounds_.max.y);
  // Only z < 0 can be hit (rays leave z = 0 toward -z); clipping keeps the window exact for a
  // mesh that crosses the plane.
  params.boundsMaxZ = real(std::min(bounds_.max.z, 0.0));
  params.tMin = real(s.tMin);
  params.nearLimit = real(s.wavelength);
  params.width = uint32_t(s.width);
  params.height = uint32_t(s.height);
  params.fanN = uint32_t(fan.n);
  params.stride = uint32_t(s.stride);
  params.offsetA = uint32_t(s.offsetA);
  params.offsetB = uint32_t(s.offsetB);
  params.seed = s.seed;
  params.lightCount = lightCount_;
  params.cull = 1u;
  out.culled = params.cull != 0;
  params.triangleCount = triangleCount_;
  params.nodeCount = nodeCount_;
  params.ka = float(s.ka);
  params.kd = float(s.kd);
  params.ambient = float(s.ambient);

  Buffer uniform(ctx_, sizeof(params), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
  std::memcpy(uniform.mapped(), &params, sizeof(params));
  std::vector<double> sineValues(fan.sines.begin(), fan.sines.end());
  for (double& v : sineValues) v = real(v);
  Buffer sines = uploadStorageBuffer(ctx_, sineValues.data(), sineValues.size() * sizeof(double));
  // The float-float variant's exact fallback: the sines, the pitch and the cell as doubles.
  std::vector<double> exactValues(fan.sines.begin(), fan.sines.end());
  exactValues.push_back(s.pitch);
  exactValues.push_back(fan.phaseCell);
  Buffer exactSines = floatFloat_ ? uploadStorageBuffer(ctx_, exactValues.data(),
                                                        exactValues.size() * sizeof(double))
                                  : Buffer();
  const VkBuffer exactSinesHandle = floatFloat_ ? exactSines.handle() : sines.handle();
  const VkBuffer exactPositionsHandle = floatFloat_ ? exactPositions_.handle() : positions_.handle();

  // Band height: bounded by the storage-buffer range, then adapted to ~0.3 s per dispatch.
  const VkDeviceSize rowBytes = VkDeviceSize(s.width) * sizeof(SampleAccum);
  const VkDeviceSize maxBytes = std::min<VkDeviceSize>(ctx_.info().maxStorageBufferRange, 256u << 20);
  int rowsByMemory = int(std::max<VkDeviceSize>(1, maxBytes / rowBytes));
  const bool coherent = kernel_ == HologramKernel::Coherent;
  out.kernel = kernel_;
  out.floatFloat = floatFloat_;
  const int groupX = coherent ? HC_COHERENT_TILE : HC_WORKGROUP_X;
  const int groupY = coherent ? HC_COHERENT_TILE : HC_WORKGROUP_Y;
  rowsByMemory = std::min<int>(rowsByMemory, int(ctx_.info().maxComputeWorkGroupCount[1]) * groupY);
  if (uint64_t(s.width) > uint64_t(ctx_.info().maxComputeWorkGroupCount[0]) * groupX)
    throw Error(ErrorKind::Device, "--size: width " + std::to_string(s.width) +
                                       " exceeds the device's dispatch limit");
  int capRows = std::min(rowsByMemory, s.height);
  if (maxTileRows > 0) capRows = std::min(capRows, maxTileRows);
  // The streaming path keeps the accumulators on the device; only a status comes back.
  Buffer output(ctx_, rowBytes * capRows,
                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | (resident ? VK_BUFFER_USAGE_TRANSFER_DST_BIT : 0),
                resident == nullptr);
  Buffer status;
  ResolveStatus* resolveStatus = nullptr;
  VkDeviceSize alignment = 16;
  const uint32_t accumulated = resident ? (reset ? 1u : uint32_t(resident->accumulated_) + 1u) : 0u;
  if (resident) {
    status = Buffer(ctx_, sizeof(ResolveStatus), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    resolveStatus = static_cast<ResolveStatus*>(status.mapped());
    *resolveStatus = ResolveStatus{};
    if (!resolve_)
      resolve_ = floatFloat_
                     ? std::make_unique<ComputeKernel>(ctx_, hologram_resolve_comp_ff_spv,
                                                       sizeof(hologram_resolve_comp_ff_spv), 4,
                                                       uint32_t(sizeof(ResolvePush)))
                     : std::make_unique<ComputeKernel>(ctx_, hologram_resolve_comp_spv,
                                                       sizeof(hologram_resolve_comp_spv), 4,
                                                       uint32_t(sizeof(ResolvePush)));
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(ctx_.physicalDevice(), &props);
    alignment = std::max<VkDeviceSize>(16, props.limits.minStorageBufferOffsetAlignment);
  }
  const size_t mCount = size_t(cgh::stridedRaysPerAxis(fan.n, s.offsetA, s.stride));
  const size_t nCount = size_t(cgh::stridedRaysPerAxis(fan.n, s.offsetB, s.stride));
  // The resolve pass adds 64 samples' ray counts in 32 bits before carrying into 64.
  if (resident && double(mCount) * double(nCount) >= double(1u << 26))
    throw Error(ErrorKind::Usage, "--theta-step/--stride: " + std::to_string(mCount) + "x" +
                                      std::to_string(nCount) +
                                      " rays per sample exceed the 2^26 a streamed frame counts");
  // The shader indexes a sample's rays with 32-bit integers.
  if (double(mCount) * double(nCount) > 2147483647.0)
    throw Error(ErrorKind::Usage, "--theta-step/--stride: " + std::to_string(mCount) + "x" +
                                      std::to_string(nCount) +
                                      " rays per sample exceed the 2^31 the GPU pass indexes");
  Buffer dumpBuffer(ctx_, dump ? mCount * nCount * sizeof(RayRecord) : 16,
                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);

  VkDescriptorBufferInfo infos[kBindings] = {
      {uniform.handle(), 0, VK_WHOLE_SIZE},   {nodes_.handle(), 0, VK_WHOLE_SIZE},
      {positions_.handle(), 0, VK_WHOLE_SIZE}, {shading_.handle(), 0, VK_WHOLE_SIZE},
      {materials_.handle(), 0, VK_WHOLE_SIZE}, {texels_.handle(), 0, VK_WHOLE_SIZE},
      {lights_.handle(), 0, VK_WHOLE_SIZE},    {sines.handle(), 0, VK_WHOLE_SIZE},
      {output.handle(), 0, VK_WHOLE_SIZE},    {dumpBuffer.handle(), 0, VK_WHOLE_SIZE},
      {normals_.handle(), 0, VK_WHOLE_SIZE},  {exactPositionsHandle, 0, VK_WHOLE_SIZE},
      {exactSinesHandle, 0, VK_WHOLE_SIZE}};
  VkWriteDescriptorSet writes[kBindings];
  for (uint32_t b = 0; b < kBindings; ++b) {
    writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[b].dstSet = set_;
    writes[b].dstBinding = b;
    writes[b].descriptorCount = 1;
    writes[b].descriptorType = b == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[b].pBufferInfo = &infos[b];
  }
  vkUpdateDescriptorSets(ctx_.device(), kBindings, writes, 0, nullptr);
  VkPipeline pipe = pipeline(s.phaseField == cgh::PhaseField::Lattice, dump != nullptr,
                             s.source == cgh::SourceModel::Cell);

  // lavapipe stops a shader after 65535 loop iterations in all (gallivm's loop limiter, shared
  // by the lanes of one SIMD batch); 6000 per lane keeps 8 divergent lanes under it. Other
  // devices get a budget that only bounds one dispatch's length.
  // The coherent kernel's loops are uniform over the workgroup (its budget counts what a SIMD
  // batch runs, invocation 0's traversal included), so it may spend more per dispatch.
  // The float-float variant's exact phase-cell fallback runs ~60 loop iterations for a ray
  // near a cell wall; the per-ray kernel charges them to its budget, the coherent one cannot
  // (its budget must stay uniform over the workgroup while the fallback is per sample), so its
  // budget leaves room for one fallback per direction (a direction costs at least 3).
  const uint32_t loopBudget =
      ctx_.info().type == "cpu" ? (coherent ? (floatFloat_ ? 3000u : 16000u) : 6000u) : (1u << 22);
  auto* accum = static_cast<SampleAccum*>(output.mapped());  // null on the streaming path

  int row = dump ? dump->row : 0;
  const int rowEnd = dump ? dump->row + 1 : s.height;
  int rows = std::min(capRows, groupY);  // a small first band measures the speed
  const double targetSeconds = 0.3;
  while (row < rowEnd) {
    rows = std::min(rows, rowEnd - row);
    const size_t tileSamples = size_t(rows) * s.width;
    if (accum) std::memset(accum, 0, tileSamples * sizeof(SampleAccum));
    TilePush push{uint32_t(row), uint32_t(rows), loopBudget, dump ? uint32_t(dump->column) : 0u};
    ResolvePush resolvePush{};
    if (resident) {
      // The tile's ranges of the sum and the mean, from offsets the device can bind.
      const VkDeviceSize first = VkDeviceSize(row) * VkDeviceSize(s.width);
      const VkDeviceSize sumOffset = first * 16 / alignment * alignment;
      const VkDeviceSize meanOffset = first * 8 / alignment * alignment;
      resolvePush.firstSum = uint32_t((first * 16 - sumOffset) / 16);
      resolvePush.firstMean = uint32_t((first * 8 - meanOffset) / 8);
      resolvePush.count = uint32_t(tileSamples);
      resolvePush.accumulated = accumulated;
      resolvePush.reset = reset ? 1u : 0u;
      resolve_->bind({{output.handle(), 0, VK_WHOLE_SIZE},
                      {resident->sum_.handle(), sumOffset, (resolvePush.firstSum + tileSamples) * 16},
                      {resident->mean_.handle(), meanOffset, (resolvePush.firstMean + tileSamples) * 8},
                      {status.handle(), 0, VK_WHOLE_SIZE}});
    }
    auto start = std::chrono::steady_clock::now();
    int passes = 0;
    for (;;) {
      if (resolveStatus) resolveStatus->done = resolveStatus->truncated = 0;
      ctx_.submitAndWait([&](VkCommandBuffer cmd) {
        if (resident && passes == 0) {
          vkCmdFillBuffer(cmd, output.handle(), 0, tileSamples * sizeof(SampleAccum), 0);
          recordBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
        }
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineLayout_, 0, 1, &set_,
                                0, nullptr);
        vkCmdPushConstants(cmd, pipelineLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
        vkCmdDispatch(cmd, (uint32_t(s.width) + groupX - 1) / groupX,
                      (uint32_t(rows) + groupY - 1) / groupY, 1);
        if (resident) {
          recordBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
          resolve_->record(cmd, &resolvePush, uint32_t((tileSamples + 63) / 64));
        }
        recordBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                      VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
      });
      ++passes;
      size_t done = 0;
      bool truncated = false;
      if (resolveStatus) {
        done = resolveStatus->done;
        truncated = resolveStatus->truncated != 0;
      } else {
        for (size_t k = 0; k < tileSamples; ++k) {
          truncated = truncated || accum[k].status == HC_SAMPLE_TRUNCATED;
          done += accum[k].status == HC_SAMPLE_DONE;
        }
      }
      if (truncated)
        throw Error(ErrorKind::Device, "device '" + ctx_.info().name +
                                           "' cut a shader loop short (driver loop limit)");
      if (progress) progress((row + rows * double(done) / double(tileSamples)) / s.height);
      if (done == tileSamples) break;
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (accum)
      for (int r = 0; r < rows; ++r)
        for (int i = 0; i < s.width; ++i) {
          const SampleAccum& a = accum[size_t(r) * s.width + i];
          out.field[size_t(row + r) * s.width + i] =
              floatFloat_ ? std::complex<float>(float(unpackFloatFloat(a.re)), float(unpackFloatFloat(a.im)))
                          : std::complex<float>(float(a.re), float(a.im));
          out.raysCast += a.raysCast;
          out.raysHit += a.raysHit;
          out.raysNear += a.raysNear;
          out.exactFallbacks += a.exactFallbacks;
        }
    row += rows;
    ++out.tiles;
    if (dump) {
      const auto* records = static_cast<const RayRecord*>(dumpBuffer.mapped());
      dump->records->resize(size_t(mCount) * nCount);
      for (size_t k = 0; k < dump->records->size(); ++k) {
        const RayRecord& r = records[k];
        (*dump->records)[k] = {r.triangle, r.wasCast, floatFloat_ ? unpackFloatFloat(r.t) : r.t,
                               floatFloat_ ? unpackFloatFloat(r.cycles) : r.cycles};
      }
    }
    out.dispatches += passes;
    // Next band: as many rows as fit the target time per dispatch at the speed just measured.
    double perRowPass = seconds / (double(rows) * passes);
    int next = perRowPass > 0 ? int(targetSeconds / perRowPass) : capRows;
    next = std::max(groupY, next / groupY * groupY);
    rows = std::min({next, capRows, std::max(rows * 4, groupY)});
  }
  if (resolveStatus) {
    auto wide = [](uint32_t lo, uint32_t hi) { return (uint64_t(hi) << 32) | lo; };
    out.raysCast = wide(resolveStatus->castLo, resolveStatus->castHi);
    out.raysHit = wide(resolveStatus->hitLo, resolveStatus->hitHi);
    out.raysNear = wide(resolveStatus->nearLo, resolveStatus->nearHi);
  }
  return out;
}

}  // namespace holocast::gpu
