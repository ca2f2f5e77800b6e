// The Vulkan angular-spectrum propagation: VkFFT (double precision) for the transforms, a
// host-formed transfer function and a small compute shader for the product. See
// propagation_pass.h for the method and its conventions.
//
// vkFFT.h is a header-only library of static functions (1.6 MB); this is the only translation
// unit that includes it. Its own warnings are silenced around the include only.
#include "holocast/gpu/propagation_pass.h"

#include <glslang/Include/glslang_c_interface.h>
#include <glslang/Public/resource_limits_c.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>

#include "holocast/gpu/compute_kernel.h"
#include "holocast/cgh/error.h"

// VkFFT 1.2.26 fills glslang's resource limits with a positional initializer written for glslang
// 11: 93 ints (MaxLights … maxDualSourceDrawBuffersEXT), then the limits. glslang 12 (Debian 12)
// inserted nine mesh-shader fields before the last int, so in C++ the initializer does not
// compile (the limits' braces land on an int) and in C it would shift every later value. While
// vkFFT.h is read, its glslang_resource_t is this struct, which takes VkFFT's list as written;
// taking its address (VkFFT passes &default_resource to glslang) gives glslang's own defaults for
// the installed version, which are the values VkFFT's list copies, plus the new fields.
namespace {
struct VkFFTGlslangResource {
  int values[93];
  glslang_limits_t limits;
  const glslang_resource_t* operator&() const { return glslang_default_resource(); }
};
}  // namespace

#define VKFFT_BACKEND 0  // Vulkan; kernels are generated as GLSL and compiled with glslang
#define glslang_resource_t VkFFTGlslangResource
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpragmas"  // an option below unknown to this compiler
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-variable"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wformat"
#pragma GCC diagnostic ignored "-Wformat-truncation"
#pragma GCC diagnostic ignored "-Wformat-overflow"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#pragma GCC diagnostic ignored "-Wstringop-overflow"
#pragma GCC diagnostic ignored "-Wrestrict"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wtype-limits"
#pragma GCC diagnostic ignored "-Wparentheses"
#pragma GCC diagnostic ignored "-Wmisleading-indentation"
#pragma GCC diagnostic ignored "-Wdangling-else"
#pragma GCC diagnostic ignored "-Wdangling-pointer"
#include <vkFFT.h>
#pragma GCC diagnostic pop
#undef glslang_resource_t

namespace holocast::gpu {
namespace {

constexpr int kMaxPadFactor = 16;        // cgh::propagate's range
constexpr int kMaxPaddedSide = 1 << 24;  // likewise
constexpr uint32_t kGroupSize = 256;

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

// The smallest n' ≥ n whose prime factors are 2, 3 and 5 (the CPU path's padded sizes).
int nextSize235(int n) {
  for (int m = std::max(n, 1);; ++m) {
    int r = m;
    for (int p : {2, 3, 5})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

void checkFft(VkFFTResult result, const char* call) {
  if (result == VKFFT_SUCCESS) return;
  throw Error(ErrorKind::Device, std::string("VkFFT: ") + call + " failed with VkFFTResult " +
                                     std::to_string(int(result)));
}

// In place: data[i] *= transfer[i], complex double, over `count` elements. A 2-D grid of
// work groups (rowGroups per row) so that grids past 65 535 × 256 elements can be dispatched.
constexpr const char* kMultiplyShader = R"(#version 450
layout(local_size_x = 256) in;
layout(std430, set = 0, binding = 0) buffer Data { dvec2 data[]; };
layout(std430, set = 0, binding = 1) readonly buffer Transfer { dvec2 transfer[]; };
layout(push_constant) uniform Push { uint count; uint rowGroups; } pc;
void main() {
  uint i = (gl_WorkGroupID.y * pc.rowGroups + gl_WorkGroupID.x) * 256u + gl_LocalInvocationID.x;
  if (i >= pc.count) return;
  dvec2 a = data[i];
  dvec2 h = transfer[i];
  data[i] = dvec2(a.x * h.x - a.y * h.y, a.x * h.y + a.y * h.x);
}
)";

// GLSL -> SPIR-V with glslang's C interface (the process is initialised by the caller).
std::vector<uint32_t> compileCompute(const char* source) {
  glslang_input_t input{};
  input.language = GLSLANG_SOURCE_GLSL;
  input.stage = GLSLANG_STAGE_COMPUTE;
  input.client = GLSLANG_CLIENT_VULKAN;
  input.client_version = GLSLANG_TARGET_VULKAN_1_0;
  input.target_language = GLSLANG_TARGET_SPV;
  input.target_language_version = GLSLANG_TARGET_SPV_1_0;
  input.code = source;
  input.default_version = 450;
  input.default_profile = GLSLANG_NO_PROFILE;
  input.messages = glslang_messages_t(GLSLANG_MSG_SPV_RULES_BIT | GLSLANG_MSG_VULKAN_RULES_BIT);
  input.resource = glslang_default_resource();
  glslang_shader_t* shader = glslang_shader_create(&input);
  if (!shader) throw Error(ErrorKind::Internal, "propagation shader: glslang_shader_create failed");
  struct ShaderGuard {
    glslang_shader_t* s;
    ~ShaderGuard() { glslang_shader_delete(s); }
  } shaderGuard{shader};
  if (!glslang_shader_preprocess(shader, &input) || !glslang_shader_parse(shader, &input))
    throw Error(ErrorKind::Internal,
                std::string("propagation shader: ") + glslang_shader_get_info_log(shader));
  glslang_program_t* program = glslang_program_create();
  struct ProgramGuard {
    glslang_program_t* p;
    ~ProgramGuard() { glslang_program_delete(p); }
  } programGuard{program};
  glslang_program_add_shader(program, shader);
  if (!glslang_program_link(program, GLSLANG_MSG_SPV_RULES_BIT | GLSLANG_MSG_VULKAN_RULES_BIT))
    throw Error(ErrorKind::Internal,
                std::string("propagation shader: ") + glslang_program_get_info_log(program));
  glslang_program_SPIRV_generate(program, GLSLANG_STAGE_COMPUTE);
  const char* messages = glslang_program_SPIRV_get_messages(program);
  if (messages && *messages)
    throw Error(ErrorKind::Internal, std::string("propagation shader: ") + messages);
  const unsigned int* words = glslang_program_SPIRV_get_ptr(program);
  return std::vector<uint32_t>(words, words + glslang_program_SPIRV_get_size(program));
}

void barrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
             VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 1, &b, 0, nullptr, 0, nullptr);
}

constexpr VkPipelineStageFlags kTransfer = VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkPipelineStageFlags kCompute = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
constexpr VkAccessFlags kShaderRW = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;

}  // namespace

struct PropagationPass::Impl {
  VulkanContext& ctx;
  int width = 0, height = 0, nx = 0, ny = 0;
  cgh::PropagationOptions options;
  VkDeviceSize paddedBytes = 0, windowBytes = 0;

  Buffer work;      // device-local, Nx × Ny complex doubles: VkFFT's buffer, transformed in place
  Buffer spectrum;  // device-local copy of the forward spectrum, for stacks (made on first use)
  Buffer transfer;  // host-visible H(fx, fy), read by the multiply shader
  Buffer staging;   // host-visible W × H window: the upload and the readback
  bool transferValid = false;
  double transferDistance = 0, transferPitch = 0, transferWavelength = 0;

  // VkFFT keeps pointers to these: they live as long as the application.
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool commandPool = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;  // VkFFT's own (its LUT upload waits on it)
  VkBuffer fftBuffer = VK_NULL_HANDLE;
  uint64_t fftBufferSize = 0;
  VkFFTApplication app{};
  bool appInitialized = false;
  bool glslangInitialized = false;

  std::unique_ptr<ComputeKernel> multiply;  // the transfer-function product (kMultiplyShader)
  uint32_t groupsX = 0, groupsY = 0;

  explicit Impl(VulkanContext& c) : ctx(c) {}
  ~Impl();
  void init(int w, int h, const cgh::PropagationOptions& o);
  void createMultiplyPipeline();
  void validate(const cgh::ComplexField& field) const;
  void fillTransfer(double distance, double pitch, double wavelength);
  void recordFft(VkCommandBuffer cmd, bool inverse);
  void recordMultiply(VkCommandBuffer cmd);
  std::vector<cgh::ComplexField> run(const cgh::ComplexField& field,
                                         const std::vector<double>& distances);
};

PropagationPass::Impl::~Impl() {
  if (device) vkDeviceWaitIdle(device);
  if (appInitialized) deleteVkFFT(&app);
  multiply.reset();
  if (fence) vkDestroyFence(device, fence, nullptr);
  if (glslangInitialized) glslang_finalize_process();
}

void PropagationPass::Impl::init(int w, int h, const cgh::PropagationOptions& o) {
  if (w < 1 || h < 1)
    throwUsage("propagation pass: field size " + std::to_string(w) + "x" + std::to_string(h) +
               " has a side < 1");
  if (o.padFactor < 1 || o.padFactor > kMaxPadFactor)
    throwUsage("propagation pass: pad factor " + std::to_string(o.padFactor) + " is outside 1 to " +
               std::to_string(kMaxPadFactor));
  if (int64_t(o.padFactor) * std::max(w, h) > kMaxPaddedSide)
    throwUsage("propagation pass: padded size " + std::to_string(o.padFactor) + " x " +
               std::to_string(std::max(w, h)) + " exceeds " + std::to_string(kMaxPaddedSide) +
               " samples");
  width = w;
  height = h;
  options = o;
  physical = ctx.physicalDevice();
  device = ctx.device();
  queue = ctx.queue();
  commandPool = ctx.commandPool();
  nx = nextSize235(o.padFactor * w);
  ny = nextSize235(o.padFactor * h);
  const VkDeviceSize complexBytes = 2 * sizeof(double);
  paddedBytes = VkDeviceSize(nx) * VkDeviceSize(ny) * complexBytes;
  windowBytes = VkDeviceSize(w) * VkDeviceSize(h) * complexBytes;
  const DeviceInfo& info = ctx.info();
  if (paddedBytes > info.maxStorageBufferRange)
    throw Error(ErrorKind::Device,
                "propagation pass: the padded grid " + std::to_string(nx) + "x" +
                    std::to_string(ny) + " needs " + std::to_string(paddedBytes) +
                    " bytes in one storage buffer; device '" + info.name + "' binds at most " +
                    std::to_string(info.maxStorageBufferRange) + " (use a smaller padFactor)");
  const uint64_t groups = (uint64_t(nx) * uint64_t(ny) + kGroupSize - 1) / kGroupSize;
  groupsX = uint32_t(std::min<uint64_t>(groups, info.maxComputeWorkGroupCount[0]));
  groupsY = uint32_t((groups + groupsX - 1) / groupsX);
  if (groupsY > info.maxComputeWorkGroupCount[1])
    throw Error(ErrorKind::Device, "propagation pass: the padded grid " + std::to_string(nx) + "x" +
                                       std::to_string(ny) + " needs too many work groups");

  work = Buffer(ctx, paddedBytes,
                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                    VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                false);
  transfer = Buffer(ctx, paddedBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  staging = Buffer(ctx, windowBytes,
                   VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);

  // glslang: reference counted by glslang itself; VkFFT is told it is initialised and so
  // neither initialises nor finalises it.
  if (!glslang_initialize_process())
    throw Error(ErrorKind::Device, "propagation pass: glslang_initialize_process failed");
  glslangInitialized = true;
  createMultiplyPipeline();

  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  HC_VK_CHECK(vkCreateFence(device, &fci, nullptr, &fence));
  fftBuffer = work.handle();
  fftBufferSize = paddedBytes;

  VkFFTConfiguration config{};
  config.FFTdim = 2;
  config.size[0] = uint64_t(nx);  // x: contiguous
  config.size[1] = uint64_t(ny);
  config.physicalDevice = &physical;
  config.device = &device;
  config.queue = &queue;
  config.commandPool = &commandPool;
  config.fence = &fence;
  config.isCompilerInitialized = 1;
  config.buffer = &fftBuffer;
  config.bufferSize = &fftBufferSize;
  config.doublePrecision = 1;
  config.normalize = 1;  // the inverse divides by Nx·Ny
  checkFft(initializeVkFFT(&app, config), "initializeVkFFT");
  appInitialized = true;
  // Touch the work buffer now: lavapipe commits device memory on first use (0.35 s for the
  // 133 MB of a 3840 × 2160 grid), which would otherwise land on the first propagation.
  ctx.submitAndWait(
      [&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, work.handle(), 0, VK_WHOLE_SIZE, 0); });
}

void PropagationPass::Impl::createMultiplyPipeline() {
  static const std::vector<uint32_t> spirv = compileCompute(kMultiplyShader);
  multiply = std::make_unique<ComputeKernel>(ctx, spirv.data(), spirv.size() * sizeof(uint32_t), 2,
                                             uint32_t(2 * sizeof(uint32_t)));
  multiply->bind({{work.handle(), 0, VK_WHOLE_SIZE}, {transfer.handle(), 0, VK_WHOLE_SIZE}});
}

void PropagationPass::Impl::validate(const cgh::ComplexField& field) const {
  if (field.width != width || field.height != height)
    throwUsage("propagation pass: field is " + std::to_string(field.width) + "x" +
               std::to_string(field.height) + ", the pass was made for " + std::to_string(width) +
               "x" + std::to_string(height));
  if (field.values.size() != size_t(width) * size_t(height))
    throw Error(ErrorKind::Internal,
                "propagation pass: field has " + std::to_string(field.values.size()) +
                    " samples, expected " + std::to_string(width) + "x" + std::to_string(height));
  if (!std::isfinite(field.pitch) || field.pitch <= 0)
    throwUsage("propagate: pitch " + number(field.pitch) + " m is not a positive length");
  if (!std::isfinite(field.wavelength) || field.wavelength <= 0)
    throwUsage("propagate: wavelength " + number(field.wavelength) + " m is not a positive length");
  for (size_t k = 0; k < field.values.size(); ++k)
    if (!std::isfinite(field.values[k].real()) || !std::isfinite(field.values[k].imag()))
      throwUsage("propagate: sample " + std::to_string(k % size_t(width)) + "," +
                 std::to_string(k / size_t(width)) + " is not finite");
}

// H on the padded grid, row-major like the data, into the host-visible buffer. H depends on
// fx², fy² only, and index k and N − k have the same |f| exactly, so rows ky ≤ Ny/2 are formed
// for kx ≤ Nx/2, mirrored in x, and written to rows ky and Ny − ky.
void PropagationPass::Impl::fillTransfer(double z, double pitch, double wavelength) {
  if (transferValid && transferDistance == z && transferPitch == pitch &&
      transferWavelength == wavelength)
    return;
  transferValid = false;
  const double inverseLambdaSquared = 1.0 / (wavelength * wavelength);
  const double du = 1.0 / (double(nx) * pitch), dv = 1.0 / (double(ny) * pitch);
  // Matsushima & Shimobaba, Eq. (13).
  const double uLimit = options.bandLimit
                            ? 1.0 / (wavelength * std::sqrt(std::pow(2 * du * z, 2) + 1))
                            : std::numeric_limits<double>::infinity();
  const double vLimit = options.bandLimit
                            ? 1.0 / (wavelength * std::sqrt(std::pow(2 * dv * z, 2) + 1))
                            : std::numeric_limits<double>::infinity();
  constexpr double kTwoPi = 2 * std::numbers::pi;
  const int halfX = nx / 2, halfY = ny / 2;
  std::vector<std::complex<double>> row(static_cast<size_t>(nx));
  auto* out = static_cast<std::complex<double>*>(transfer.mapped());
  for (int ky = 0; ky <= halfY; ++ky) {
    const double fy = ky * dv;
    std::fill(row.begin(), row.end(), std::complex<double>(0, 0));
    if (fy <= vLimit) {
      const double rest = inverseLambdaSquared - fy * fy;
      for (int kx = 0; kx <= halfX; ++kx) {
        const double fx = kx * du;
        if (fx > uLimit) break;
        const double s = rest - fx * fx;
        if (!(s > 0)) break;  // evanescent from here on
        const double cycles = z * std::sqrt(s);
        const double phase = kTwoPi * (cycles - std::nearbyint(cycles));
        row[size_t(kx)] = {std::cos(phase), std::sin(phase)};
      }
      for (int kx = halfX + 1; kx < nx; ++kx) row[size_t(kx)] = row[size_t(nx - kx)];
    }
    std::memcpy(out + size_t(ky) * size_t(nx), row.data(), size_t(nx) * sizeof(row[0]));
    if (ky > 0 && ny - ky != ky)
      std::memcpy(out + size_t(ny - ky) * size_t(nx), row.data(), size_t(nx) * sizeof(row[0]));
  }
  transferValid = true;
  transferDistance = z;
  transferPitch = pitch;
  transferWavelength = wavelength;
}

void PropagationPass::Impl::recordFft(VkCommandBuffer cmd, bool inverse) {
  // VkFFT places barriers between its own dispatches, not before the first or after the last.
  barrier(cmd, kCompute | kTransfer, kShaderRW | VK_ACCESS_TRANSFER_WRITE_BIT, kCompute, kShaderRW);
  VkFFTLaunchParams launch{};
  launch.commandBuffer = &cmd;
  launch.buffer = &fftBuffer;
  checkFft(VkFFTAppend(&app, inverse ? 1 : -1, &launch), "VkFFTAppend");
  barrier(cmd, kCompute, kShaderRW, kCompute | kTransfer,
          kShaderRW | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
}

void PropagationPass::Impl::recordMultiply(VkCommandBuffer cmd) {
  const uint32_t push[2] = {uint32_t(uint64_t(nx) * uint64_t(ny)), groupsX};
  multiply->record(cmd, push, groupsX, groupsY);
}

std::vector<cgh::ComplexField> PropagationPass::Impl::run(
    const cgh::ComplexField& field, const std::vector<double>& distances) {
  validate(field);
  for (double z : distances)
    if (!std::isfinite(z)) throwUsage("propagate: distance " + number(z) + " m is not finite");
  std::vector<cgh::ComplexField> results;
  if (distances.empty()) return results;
  const bool stack = distances.size() > 1;
  if (stack && !spectrum.handle())
    spectrum = Buffer(ctx, paddedBytes,
                      VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);

  // Row j of the window <-> row j of the padded grid, columns 0 … W−1.
  const VkDeviceSize rowBytes = VkDeviceSize(width) * 2 * sizeof(double);
  std::vector<VkBufferCopy> upload(static_cast<size_t>(height)), download(upload.size());
  for (int j = 0; j < height; ++j) {
    const VkDeviceSize window = VkDeviceSize(j) * rowBytes;
    const VkDeviceSize padded = VkDeviceSize(j) * VkDeviceSize(nx) * 2 * sizeof(double);
    upload[size_t(j)] = {window, padded, rowBytes};
    download[size_t(j)] = {padded, window, rowBytes};
  }
  std::memcpy(staging.mapped(), field.values.data(), size_t(windowBytes));

  results.reserve(distances.size());
  for (size_t k = 0; k < distances.size(); ++k) {
    // The device is idle here (each submission is waited for), so the host may rewrite H and
    // the staging buffer; vkQueueSubmit makes those (coherent) host writes visible.
    fillTransfer(distances[k], field.pitch, field.wavelength);
    ctx.submitAndWait([&](VkCommandBuffer cmd) {
      if (k == 0) {
        vkCmdFillBuffer(cmd, work.handle(), 0, VK_WHOLE_SIZE, 0);
        barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT, kTransfer,
                VK_ACCESS_TRANSFER_WRITE_BIT);
        vkCmdCopyBuffer(cmd, staging.handle(), work.handle(), uint32_t(upload.size()),
                        upload.data());
        recordFft(cmd, false);
        if (stack) {
          VkBufferCopy all{0, 0, paddedBytes};
          vkCmdCopyBuffer(cmd, work.handle(), spectrum.handle(), 1, &all);
        }
      } else {
        VkBufferCopy all{0, 0, paddedBytes};
        vkCmdCopyBuffer(cmd, spectrum.handle(), work.handle(), 1, &all);
      }
      barrier(cmd, kTransfer | kCompute,
              VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | kShaderRW, kCompute,
              kShaderRW);
      recordMultiply(cmd);
      recordFft(cmd, true);
      vkCmdCopyBuffer(cmd, work.handle(), staging.handle(), uint32_t(download.size()),
                      download.data());
      barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
              VK_ACCESS_HOST_READ_BIT);
    });
    cgh::ComplexField out;
    out.width = width;
    out.height = height;
    out.pitch = field.pitch;
    out.wavelength = field.wavelength;
    out.values.resize(size_t(width) * size_t(height));
    std::memcpy(out.values.data(), staging.mapped(), size_t(windowBytes));
    results.push_back(std::move(out));
    // The next distance's window readback overwrote the field's upload: only k == 0 uploads.
  }
  return results;
}

PropagationPass::PropagationPass(VulkanContext& ctx, int width, int height,
                                 const cgh::PropagationOptions& options)
    : impl_(std::make_unique<Impl>(ctx)) {
  requireFloat64(ctx, "the Vulkan propagation", "VkFFT runs it in double precision");
  impl_->init(width, height, options);  // on a throw, ~Impl releases what was made
}

PropagationPass::~PropagationPass() = default;

cgh::ComplexField PropagationPass::propagate(const cgh::ComplexField& field,
                                                 double distance) {
  return std::move(impl_->run(field, {distance}).front());
}

std::vector<cgh::ComplexField> PropagationPass::propagateStack(
    const cgh::ComplexField& field, const std::vector<double>& distances) {
  return impl_->run(field, distances);
}

int PropagationPass::width() const { return impl_->width; }
int PropagationPass::height() const { return impl_->height; }
int PropagationPass::paddedWidth() const { return impl_->nx; }
int PropagationPass::paddedHeight() const { return impl_->ny; }

}  // namespace holocast::gpu
