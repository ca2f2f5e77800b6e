// One hologram render from a scene file: import -> hologram-frame geometry -> BVH -> hologram
// (Vulkan or CPU reference) -> field. Shared by `holocast render`, `holocast bench` and tests.
#pragma once

#include <atomic>
#include <complex>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "holocast/anim/scene_posing.h"
#include "holocast/anim/animation_selection.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"

#include "holocast/gpu/hologram_kernel.h"

namespace holocast::gpu {
class VulkanContext;
}

namespace holocast::cli {

// Vulkan: the hologram pass on a Vulkan device. Cpu: the double-precision reference.
// FastCpu: the direction-coherent CPU path (cgh/hologram_fast_cpu.h), for machines without
// a GPU. Auto (the CLI's default): resolveBackend picks Vulkan when a non-CPU Vulkan device
// exists (or --device names one), else FastCpu.
enum class Backend { Vulkan, Cpu, FastCpu, Auto };

// The Vulkan hologram kernel: PerRay (a BVH traversal per ray), Coherent (direction-major:
// the rays of a tile of samples along one direction share one candidate list), Plain (the seed
// method written plainly, for the bench's baseline). Auto: the fastest exact one.
enum class Kernel { Auto, PerRay, Coherent, Plain };

// The --kernel names, one row per kernel: a kernel joins the CLI (and `holocast bench
// --kernels`) by its row here.
struct KernelName {
  const char* name;
  Kernel kernel;
};
const std::vector<KernelName>& kernelNames();
// Error(Usage) naming --kernel and the accepted names for an unknown one.
Kernel parseKernel(const std::string& name);
const char* kernelName(Kernel kernel);
// What Auto means on the Vulkan backend: the fastest exact kernel built.
Kernel resolveKernel(Kernel kernel);
// The kernel a Vulkan hologram pass runs for `kernel` over a scene of `triangles`: Auto is the
// faster of the exact kernels as measured on lavapipe, the coherent one from
// kCoherentAutoTriangles triangles up and the per-ray one below (docs/precision.md).
constexpr size_t kCoherentAutoTriangles = 1000;
gpu::HologramKernel resolveKernel(Kernel kernel, const gpu::VulkanContext& ctx, size_t triangles);

struct RenderRequest {
  std::string scenePath;
  // When set, the scene to render instead of importing scenePath (which then only names it):
  // the bench's replicated scenes (holocast bench --scaling).
  std::shared_ptr<const cgh::Scene> scene;
  cgh::HologramSettings settings;
  anim::PlacementOptions placement;  // fitHalfAngle is filled from the fan
  Backend backend = Backend::Vulkan;
  Kernel kernel = Kernel::Auto;
  // The exact kernels' arithmetic: Auto follows the device (double if it may use it); FloatFloat
  // forces the float-float variant (bench --no-fp64 times both on one device).
  gpu::KernelPrecision precision = gpu::KernelPrecision::Auto;
  std::string device;        // --device NAME|INDEX; empty = automatic
  bool progress = false;     // draw a progress bar on stderr
  int maxTileRows = 0;       // 0 = automatic
  // Kernel::Plain only: > 0 computes just the first sampleLimit samples (row-major), the rest of
  // the field stays 0; the bench times the plain kernel on big scenes that way (its cost per
  // sample is the same for every sample).
  size_t sampleLimit = 0;
  // Stop once the geometry is built: result.triangles, width and height, no device, no hologram
  // (the bench sizes its runs with it).
  bool geometryOnly = false;
  std::string quality = "interactive";  // for the metadata only
  std::string animationText;  // --animation as given, for the metadata (reconstruct --truth)
  bool force = false;        // start even when the estimate says it would take hours
  double timeSeconds = 0.0;  // --time: the scene is posed at this time (glTF animation)
  anim::AnimationSelection animation;
  double refuseAboveSeconds = 3600;
  // The SLM encoding (--slm and the encoding options); empty: spec §7's kinoform.
  std::optional<cgh::SlmEncoding> encoding;
  // --planes cycle: frame n fills bitplane slot n mod slots (engine::StreamSettings::cyclePlanes).
  bool cyclePlanes = false;
  // Extra world-frame transforms per Scene::nodes index, applied after posing as
  // anim::AnimatedScene::setNodeOffset's are (empty: none). --fit is then computed from the
  // scene without them, so that an offset moves a node instead of re-centring the scene.
  std::vector<glm::dmat4> nodeOffsets;
  // When set and it becomes true, the render stops early and runRender throws RenderCancelled:
  // the CPU paths at their next row or tile, the Vulkan kernels after their current dispatch.
  const std::atomic<bool>* cancel = nullptr;
};

// What runRender throws once RenderRequest::cancel became true (the Python binding's Ctrl-C).
class RenderCancelled : public Error {
 public:
  RenderCancelled() : Error(ErrorKind::Internal, "the render was cancelled") {}
};

struct RenderResult {
  int width = 0, height = 0;
  std::vector<std::complex<float>> field;  // complex64, row-major, row 0 at the top
  uint64_t raysCast = 0, raysHit = 0;
  uint64_t raysNear = 0;            // nearest hits within one wavelength, dropped
  uint64_t exactFallbacks = 0;  // fast-cpu: (ray, triangle) tests by the scalar reference test;
                                // coherent kernel: edge decisions left to the exact test
  // fast-cpu: (ray, triangle) pairs the filter left to the reference's test, and hits whose
  // phase cell it left to the reference's divisions (docs/precision.md, "The filter").
  uint64_t filterExactTests = 0, exactCells = 0, candidateTests = 0;
  uint64_t raysEstimated = 0;       // the estimate made before starting
  double secondsEstimated = 0;
  size_t trianglesBehindPlane = 0;  // removed: they can never be hit
  double seconds = 0;        // the hologram computation alone (upload excluded)
  double setupSeconds = 0;   // import, geometry, BVH, device and upload
  std::string deviceName;
  std::string kernel;            // kernelName() of the kernel that ran ("" for the CPU backends)
  bool floatFloat = false;       // the Vulkan kernel ran its float-float variant (no fp64)
  size_t samplesComputed = 0;    // width x height, or the sampleLimit
  Backend backend = Backend::Vulkan;  // the one that ran (Auto resolved)
  cgh::Fan fan;
  double cellDistance = 0;   // the distance --phase-cell auto sized the cells at (spec §5b)
  size_t triangles = 0;
  int tiles = 0;
  bool culled = false;
  std::vector<std::string> warnings;  // the importer's
};

// The host memory a render holds at its peak, a sample (runRender refuses a --size above what
// is available: engine::requireMemory).
constexpr uint64_t kRenderBytesPerSample = 24;

// Validation is on when HOLOCAST_VALIDATION=1; any validation message then fails the render
// (Error(Device) quoting the first). A field that would not fit in the memory available is
// refused first (Error(Usage) naming the bytes needed and available). Before the hologram
// starts, the rays it will cast and the time that takes are estimated; above
// request.refuseAboveSeconds it is refused (Error(Usage) with the estimate) unless
// request.force.
RenderResult runRender(const RenderRequest& request);

// The scene of a request as runRender sees it: imported, fitted, posed at its time, in the
// hologram frame, without the triangles behind the plane. Throws what runRender throws for it.
cgh::SceneGeometry loadRenderGeometry(const RenderRequest& request,
                                          std::vector<std::string>* warnings = nullptr,
                                          size_t* trianglesBehindPlane = nullptr);

// spec §8 metadata for PREFIX.json (field_hash is added by writeHologramFiles).
nlohmann::json renderMetadata(const RenderRequest& request, const RenderResult& result);

bool validationRequested();

// Auto -> Vulkan when `device` is given or gpu::listDevices() has a device whose type is not
// "cpu" (lavapipe is "cpu"), else FastCpu (also when there is no Vulkan loader or driver at all).
// Other backends are returned unchanged.
Backend resolveBackend(Backend backend, const std::string& device);

// The backend a stream runs on (holocast stream, record, replay, the demo): resolveBackend of
// the request's, a Vulkan kernel named on the command line meaning Vulkan as for render; the
// CPU reference and the plain kernel are refused (Error(Usage), naming `who`).
void resolveStreamBackend(RenderRequest& request, const std::string& who);

// "vulkan", "cpu", "fast-cpu", "auto": the names of --backend and of the JSON's "backend".
const char* backendName(Backend backend);

// Throws Error(Device) naming the first of the context's validation messages, if it has any
// (with validation on, any message fails the command).
void throwOnValidationMessages(const gpu::VulkanContext& ctx);

// Rough throughput (rays per second) of a device type ("cpu", "integrated", "discrete", ...) or
// of the CPU reference or fast path, for the estimate.
double expectedRaysPerSecond(const std::string& deviceType, Backend backend);

}  // namespace holocast::cli
