// The Vulkan hologram pass: uploads a SceneGeometry and its BVH, then computes holograms
// (spec §2–§6) with gpu/shaders/hologram.comp. An animated scene keeps one pass and calls
// update() per frame, which uploads only the buffers that changed (see update()).
//
// Tiles: the hologram is computed in bands of rows, each one dispatch, so that (a) the output of
// a band stays within the device's maxStorageBufferRange (lavapipe: 128 MiB) and (b) a dispatch
// lasts a fraction of a second (progress, ETA, no driver watchdog). Band heights adapt to the
// measured speed; results do not depend on them (each sample is summed by one invocation).
// Variants: specialization constants drop texture, point-light, vertex-normal and phase-lattice
// code for scenes and settings that do not need them.
// Ownership: borrows the VulkanContext (must outlive the pass). Not thread-safe: construction,
// update(), compute() and traceSample() must not overlap (one thread, or the caller's lock);
// each returns only when the device work it submitted has finished.
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include "holocast/gpu/compute_kernel.h"
#include "holocast/gpu/device_field.h"
#include "holocast/gpu/hologram_kernel.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::gpu {

struct GpuHologram {
  int width = 0, height = 0;
  std::vector<std::complex<float>> field;  // row-major, row 0 at the top
  uint64_t raysCast = 0, raysHit = 0;
  uint64_t raysNear = 0;  // nearest hits within one wavelength: dropped (docs/precision.md)
  int tiles = 0;
  int dispatches = 0;  // tiles times the passes their loop budget needed
  bool culled = false;  // rays outside the scene bounds' directions were skipped
  HologramKernel kernel = HologramKernel::Coherent;  // the kernel that computed it
  // Coherent kernel, compute() only (0 otherwise): ray/triangle edge decisions the float filter
  // could not make and left to the exact double test (docs/precision.md).
  uint64_t exactFallbacks = 0;
  bool floatFloat = false;  // computed by the float-float variant (no shaderFloat64)
};

// Which shader features a scene uses (leave out what a scene does not need).
struct SceneFeatures {
  bool textures = false;
  bool pointLights = false;
  bool vertexNormals = false;
  bool spotLights = false;
  bool emission = false;  // a material has a self-luminous term (spec §3)
  bool operator==(const SceneFeatures&) const = default;
};
SceneFeatures sceneFeatures(const cgh::SceneGeometry& geometry);

// What changed in a frame's geometry since the last upload (HologramPass::update).
using GeometryChange = cgh::GeometryChange;

// What one update() (or the construction) sent to the device: data bytes (not padding) and the
// number of buffers written.
struct UploadStats {
  uint64_t bytes = 0;
  uint32_t buffers = 0;
};

class HologramPass {
 public:
  // Throws Error(Device) when the BVH is deeper than the shader's stack (HC_BVH_STACK).
  // `bvh` must be built over `geometry.position` (slot order = bvh.primIndex order).
  // `kernel`: see HologramKernel (Plain: Error(Usage)); setKernel() changes it later.
  // `precision`: fixed for the pass's life (the position buffer is laid out for it); Float64 on a
  // context without double (DeviceInfo::float64 false) is Error(Device). A DeviceField holds the
  // running sum in the format of the pass that accumulates into it: use it with one precision.
  HologramPass(VulkanContext& ctx, const cgh::SceneGeometry& geometry, const cgh::Bvh& bvh,
               HologramKernel kernel = HologramKernel::PerRay,
               KernelPrecision precision = KernelPrecision::Auto);
  ~HologramPass();
  HologramPass(const HologramPass&) = delete;
  HologramPass& operator=(const HologramPass&) = delete;

  // progress(fraction of rows done) is called after each tile. `maxTileRows` > 0 caps the band
  // height (tests use it to exercise tiling).
  GpuHologram compute(const cgh::HologramSettings& settings, const cgh::Fan& fan,
                      const std::function<void(double)>& progress = {}, int maxTileRows = 0);

  // The streaming form of compute(): the hologram of `settings` (one stride offset) is added to
  // `field`'s running sum on the device, or starts it over when `reset` (or when field holds
  // nothing yet), and field's mean becomes sum / accumulated. The mean of one sub-frame is bit
  // for bit compute()'s field; the mean of the s² offsets of a stride is the full-quality field
  // (spec §6) to float rounding. Nothing but a 32-byte status per dispatch is read back; the
  // returned GpuHologram has the counts and no field. field's size must be settings' (else
  // Error(Internal)); more than 2^26 rays per sample: Error(Usage).
  GpuHologram accumulate(const cgh::HologramSettings& settings, const cgh::Fan& fan,
                         DeviceField& field, bool reset, int maxTileRows = 0);

  // Every ray of sample (i, j), in the strided fan's order (n outer, m inner) and without culling:
  // what holocast check-numerics compares ray by ray with the CPU reference.
  std::vector<cgh::RayRecord> traceSample(const cgh::HologramSettings& settings,
                                     const cgh::Fan& fan, int i, int j);

  // Per-frame geometry update: uploads the buffers `change` names, read from `geometry` and
  // `bvh` (which must be the frame's geometry and a tree over its positions), and nothing else.
  //   positions -> the double position buffer, in slot order: triangles x 72 bytes (the
  //                float-float variant: twice, as float-float pairs and as doubles);
  //                also takes geometry.bounds for the culling window (no upload).
  //   normals   -> vertex normals + flags (TriangleNormals): triangles x 40 bytes.
  //   nodes     -> bvh.nodes: nodes x 32 bytes.
  //   lights    -> geometry.lights: lights x 32 bytes.
  //   topology  -> positions, normals and nodes as above, plus the static TriangleShading
  //                re-sorted to the new bvh.primIndex: triangles x 72 bytes more.
  // Materials and textures are never re-uploaded: they must be the construction's (a frame
  // moves, deforms or re-lights the same scene). Without topology, texcoords, rest positions,
  // materials and phase ids are not read either.
  // Preconditions, checked (Error(Internal), the pass unchanged): the triangle count equals the
  // construction's (whatever `change` says); the per-vertex arrays have 3 entries per triangle;
  // bvh.primIndex has one entry per triangle, each below the count (or none: identity, as at
  // construction); without topology, bvh.primIndex equals the one last uploaded and (with nodes)
  // the node count is unchanged. With topology the depth is checked as at construction
  // (Error(Device)). Not checked: that the flags set cover what really changed (a moved vertex
  // without `positions` keeps its old position on the device) and that bvh's boxes contain the
  // triangles (cgh::refitBvh / buildBvh over geometry.position make them so).
  // Features: a pass's shader variant (features()) is chosen at construction; an update whose
  // geometry needs a feature the variant lacks (vertex normals or texcoords appear, a point or
  // spot light is added) widens features() and rebuilds the pipelines, so results stay right; a
  // feature no longer used stays on (the variant handles every triangle per its own flags). So
  // after any sequence of updates the field equals, bit for bit, that of a fresh pass built from
  // the same geometry and bvh whenever both have the same features().
  // A change with nothing set uploads nothing (0 bytes, no submission). Host staging memory is one
  // persistent buffer, grown when a frame needs more; a device buffer is reallocated only when
  // its data outgrows it. Returns what this call uploaded; waits for the copies to finish, so
  // `geometry` and `bvh` may be changed as soon as it returns.
  UploadStats update(const cgh::SceneGeometry& geometry, const cgh::Bvh& bvh,
                     const GeometryChange& change);

  // Bytes uploaded so far: the construction's (every buffer) plus every update's.
  uint64_t bytesUploaded() const { return bytesUploaded_; }

  const SceneFeatures& features() const { return features_; }
  HologramKernel kernel() const { return kernel_; }
  bool floatFloat() const { return floatFloat_; }
  void setKernel(HologramKernel kernel);
  uint32_t triangleCount() const { return triangleCount_; }
  uint32_t nodeCount() const { return nodeCount_; }

 private:
  struct Dump {
    int column = 0, row = 0;
    std::vector<cgh::RayRecord>* records = nullptr;
  };
  GpuHologram run(const cgh::HologramSettings& settings, const cgh::Fan& fan,
                  const std::function<void(double)>& progress, int maxTileRows, const Dump* dump,
                  DeviceField* resident = nullptr, bool reset = false);
  VkPipeline pipeline(bool phaseLattice, bool rayDump, bool cellSource);
  VkShaderModule module(HologramKernel kernel);
  void destroyPipelines();

  VulkanContext& ctx_;
  SceneFeatures features_;
  cgh::Aabb bounds_;
  uint32_t triangleCount_ = 0, nodeCount_ = 0, lightCount_ = 0;
  std::vector<uint32_t> primIndex_;  // the slot order last uploaded (empty: identity)
  Buffer nodes_, positions_, normals_, shading_, materials_, texels_, lights_;
  Buffer exactPositions_;  // float-float variant only: the positions as doubles (exact fallback)
  Buffer staging_;  // host-visible, persistent, for update(); grown on demand
  uint64_t bytesUploaded_ = 0;
  HologramKernel kernel_ = HologramKernel::PerRay;
  bool floatFloat_ = false;
  VkShaderModule module_ = VK_NULL_HANDLE, coherentModule_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  std::map<int, VkPipeline> pipelines_;
  std::unique_ptr<ComputeKernel> resolve_;  // hologram_resolve.comp, made on first accumulate()
};

// Depth of the tree (root = 1).
int bvhDepth(const cgh::Bvh& bvh);

}  // namespace holocast::gpu
