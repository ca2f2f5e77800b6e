// holocast-demo: the interactive demo of the streaming engine. A small control
// window (GLFW) where the keyboard and the mouse move one node of a scene while the hologram
// streams to the chosen sinks, with a preview of the kinoform (or of a numerical reconstruction
// of it) in the window and a status line in its title.
//
//   holocast-demo [SCENE] [--node NAME] [--sink SPEC]... [--step L] [--frames N] [--auto]
//                 [--hold S] [--depth L] [--reconstruct] [hologram options of holocast stream]
//
// Keys: arrows move the node in x / y, PageUp or W nearer the hologram (+z), PageDown or S
// farther (−z), R puts it back, V toggles kinoform / reconstruction, Q or Escape quits; a left
// drag moves it in x / y (10 pixels per step). Offsets are in the scene's world frame and
// units (metres, before --fit's scaling), applied with AnimatedScene::setNodeOffset.
// --auto moves the node along a fixed path, one corner every kAutoHold frames (the keys then
// only toggle the view and quit), so that a run is the same every time and needs no input (the
// tests). --hold keeps the last frame on the sinks and in the window, which is not polled then.
//
// Threads: engine::runFrameLoop runs on the main thread, because the display sink opens, polls
// and closes its GLFW window on the thread that runs the loop and GLFW allows that only on the
// main thread. The control window is polled and drawn from the loop's onFrame callback (every
// frame, main thread). The control callback runs on the loop's posing thread: it reads the
// offset that the key and mouse callbacks write, under a mutex, and returns false once a quit
// was asked for. A GlfwSession lives as long as the window, so a display sink's close does not
// terminate GLFW under it.
// Preview: a frame of W × H levels is shown at an integer scale, the largest k ≤ 16 with
// k·W ≤ 512 and k·H ≤ 384 (nearest neighbour), or, for a larger frame, decimated by the smallest
// d with W/d ≤ 512 and H/d ≤ 384 (every d-th level, not averaged: the levels are phases). It is
// drawn with glDrawPixels (GL_LUMINANCE), so a level g shows as (g, g, g) at the window's
// top-left; without OpenGL the window shows only the status line. The reconstruction (key V)
// averages the phase-only field exp(i 2π g / 256) over f × f blocks (f: the smallest integer
// bringing the longer side to ≤ 256 samples; the pitch grows f-fold, so the image has the
// resolution of a smaller aperture) and propagates it to z = −depth on the CPU
// (cgh/propagation.h), at most five times a second.
// Exit status: 0 at the end (frames done, quit, window closed, Ctrl-C), 2 for a usage error,
// 1 otherwise (a sink gone mid-stream included), with one line `holocast-demo: error: ...`.
#include <GLFW/glfw3.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "holocast/anim/animated_scene.h"
#include "holocast/device/display.h"
#include "holocast/device/sink.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/cli/commands.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/runtime/engine/frame_loop.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/progress.h"
#include "holocast/cgh/propagation.h"
#include "holocast/cgh/reconstruction.h"
#include "holocast/cgh/units.h"

namespace holocast::demo {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kPreviewMaxWidth = 512, kPreviewMaxHeight = 384, kPreviewMaxScale = 16;
constexpr int kReconstructionMaxSide = 256;
constexpr double kPixelsPerStep = 10;  // mouse drag
constexpr uint64_t kAutoHold = 4;      // --auto: frames at each corner of the path
// --auto's path, in steps: a square in x / y, then a step in z and back.
constexpr int kAutoPath[][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};

std::atomic<bool> gInterrupted{false};
extern "C" void holocastDemoOnInterrupt(int) { gInterrupted = true; }

struct DemoOptions {
  std::string scene;  // empty: the README render's pyramids (cli::shippedScene)
  std::string node;
  std::vector<std::string> sinks;
  bool allowPrimary = false;
  std::string step = "1mm";
  int frames = 0;
  double fps = 0;
  bool autoPath = false;
  std::string hold = "0s";
  std::string depth;  // the reconstruction's focus; default --fit's distance, else 150 mm
  bool reconstruct = false;
  cli::RenderOptions render;
};

// What the window's callbacks (main thread) and the control callback (posing thread) share.
struct SharedControl {
  std::mutex mutex;
  glm::dvec3 offset{0.0};  // metres, scene world frame
  uint64_t moves = 0;      // offsets the posing thread applied that differed from the last
  glm::dvec3 applied{0.0};
  std::atomic<bool> quit{false};
};

struct Preview {
  int width = 0, height = 0;  // the window's size in pixels
  int scale = 1;              // > 0: upscaled k-fold; the decimation when `decimate`
  bool decimate = false;
};

Preview previewOf(int width, int height) {
  Preview p;
  if (width <= kPreviewMaxWidth && height <= kPreviewMaxHeight) {
    p.scale = std::max(
        1, std::min({kPreviewMaxScale, kPreviewMaxWidth / width, kPreviewMaxHeight / height}));
    p.width = width * p.scale;
    p.height = height * p.scale;
  } else {
    p.decimate = true;
    p.scale = std::max((width + kPreviewMaxWidth - 1) / kPreviewMaxWidth,
                       (height + kPreviewMaxHeight - 1) / kPreviewMaxHeight);
    p.width = std::max(1, width / p.scale);
    p.height = std::max(1, height / p.scale);
  }
  return p;
}

// The image (w × h gray, row 0 at the top) resampled to the preview's size, nearest neighbour,
// stored bottom row first as glDrawPixels reads it.
void resample(std::span<const uint8_t> image, int w, int h, const Preview& p,
              std::vector<uint8_t>& out) {
  out.resize(size_t(p.width) * size_t(p.height));
  for (int y = 0; y < p.height; ++y) {
    const int sy = std::min(h - 1, int(int64_t(y) * h / p.height));
    uint8_t* row = out.data() + size_t(p.height - 1 - y) * size_t(p.width);
    for (int x = 0; x < p.width; ++x) {
      const int sx = std::min(w - 1, int(int64_t(x) * w / p.width));
      row[x] = image[size_t(sy) * size_t(w) + size_t(sx)];
    }
  }
}

// The kinoform's reconstruction at z = −depth on a block-averaged grid (see the header).
std::vector<uint8_t> reconstruct(std::span<const uint8_t> levels, int width, int height,
                                 double pitch, double wavelength, double depth, int& outWidth,
                                 int& outHeight) {
  const int f =
      std::max(1, (std::max(width, height) + kReconstructionMaxSide - 1) / kReconstructionMaxSide);
  cgh::ComplexField field;
  field.width = std::max(1, width / f);
  field.height = std::max(1, height / f);
  field.pitch = pitch * f;
  field.wavelength = wavelength;
  field.values.assign(size_t(field.width) * size_t(field.height), {0.0, 0.0});
  const double toPhase = 2.0 * 3.14159265358979323846 / 256.0;
  for (int j = 0; j < field.height * f; ++j)
    for (int i = 0; i < field.width * f; ++i)
      field.values[size_t(j / f) * size_t(field.width) + size_t(i / f)] +=
          std::polar(1.0 / (f * f), toPhase * levels[size_t(j) * size_t(width) + size_t(i)]);
  const std::vector<double> image = cgh::intensity(cgh::propagate(field, -depth));
  const std::vector<double> images[] = {image};
  outWidth = field.width;
  outHeight = field.height;
  return cgh::toneMap(image, std::max(cgh::whiteLevel(images), 1e-300));
}

class ControlWindow {
 public:
  ControlWindow(const Preview& preview, SharedControl& control, double step, bool autoPath,
                bool reconstruction)
      : preview_(preview),
        control_(control),
        step_(step),
        autoPath_(autoPath),
        reconstruction_(reconstruction) {
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    glfwWindowHint(GLFW_FOCUS_ON_SHOW, GLFW_FALSE);
    window_ = glfwCreateWindow(preview.width, preview.height, "holocast-demo", nullptr, nullptr);
    if (!window_) {
      // No OpenGL for this display (e.g. an X server without GLX): the status line only.
      std::fprintf(stderr,
                   "holocast-demo: no OpenGL context here; the window shows the status only\n");
      glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
      window_ = glfwCreateWindow(preview.width, preview.height, "holocast-demo", nullptr, nullptr);
      if (!window_)
        throw Error(ErrorKind::Device, "glfwCreateWindow failed for the control window");
    } else {
      gl_ = true;
      glfwMakeContextCurrent(window_);
      glfwSwapInterval(0);  // the loop's pace is the sinks', not this window's
    }
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
      static_cast<ControlWindow*>(glfwGetWindowUserPointer(w))->onKey(key, action);
    });
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
      static_cast<ControlWindow*>(glfwGetWindowUserPointer(w))->onButton(button, action);
    });
    glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
      static_cast<ControlWindow*>(glfwGetWindowUserPointer(w))->onCursor(x, y);
    });
  }
  ~ControlWindow() { glfwDestroyWindow(window_); }
  ControlWindow(const ControlWindow&) = delete;
  ControlWindow& operator=(const ControlWindow&) = delete;

  bool reconstruction() const { return reconstruction_; }

  // Events; a closed window asks the stream to end. `idle`: nothing new to compute, so wait a
  // little for input instead of spinning the loop.
  void poll(bool idle) {
    if (idle)
      glfwWaitEventsTimeout(1.0 / 60.0);
    else
      glfwPollEvents();
    if (glfwWindowShouldClose(window_)) control_.quit = true;
  }

  // image: w × h gray, row 0 at the top.
  void draw(std::span<const uint8_t> image, int w, int h) {
    if (!gl_) return;
    resample(image, w, h, preview_, pixels_);
    int fbWidth = 0, fbHeight = 0;
    glfwGetFramebufferSize(window_, &fbWidth, &fbHeight);
    glViewport(0, 0, fbWidth, fbHeight);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelZoom(float(fbWidth) / float(preview_.width), float(fbHeight) / float(preview_.height));
    glRasterPos2f(-1.0f, -1.0f);
    glDrawPixels(preview_.width, preview_.height, GL_LUMINANCE, GL_UNSIGNED_BYTE, pixels_.data());
    glfwSwapBuffers(window_);
  }

  void setTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

 private:
  void move(double dx, double dy, double dz) {
    std::lock_guard<std::mutex> lock(control_.mutex);
    control_.offset += glm::dvec3(dx, dy, dz) * step_;
  }
  void onKey(int key, int action) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    if (key == GLFW_KEY_Q || key == GLFW_KEY_ESCAPE) {
      control_.quit = true;
      return;
    }
    if (key == GLFW_KEY_V && action == GLFW_PRESS) {
      reconstruction_ = !reconstruction_;
      return;
    }
    if (autoPath_) return;
    switch (key) {
      case GLFW_KEY_LEFT:
        move(-1, 0, 0);
        break;
      case GLFW_KEY_RIGHT:
        move(1, 0, 0);
        break;
      case GLFW_KEY_UP:
        move(0, 1, 0);
        break;
      case GLFW_KEY_DOWN:
        move(0, -1, 0);
        break;
      case GLFW_KEY_PAGE_UP:
      case GLFW_KEY_W:
        move(0, 0, 1);
        break;
      case GLFW_KEY_PAGE_DOWN:
      case GLFW_KEY_S:
        move(0, 0, -1);
        break;
      case GLFW_KEY_R: {
        std::lock_guard<std::mutex> lock(control_.mutex);
        control_.offset = glm::dvec3(0.0);
        break;
      }
      default:
        break;
    }
  }
  void onButton(int button, int action) {
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;
    dragging_ = action == GLFW_PRESS;
    if (dragging_) glfwGetCursorPos(window_, &lastX_, &lastY_);
  }
  void onCursor(double x, double y) {
    if (!dragging_ || autoPath_) return;
    // Screen y grows downwards, the scene's y upwards.
    move((x - lastX_) / kPixelsPerStep, (lastY_ - y) / kPixelsPerStep, 0);
    lastX_ = x;
    lastY_ = y;
  }

  GLFWwindow* window_ = nullptr;
  bool gl_ = false;
  Preview preview_;
  SharedControl& control_;
  double step_;
  bool autoPath_;
  bool reconstruction_;
  bool dragging_ = false;
  double lastX_ = 0, lastY_ = 0;
  std::vector<uint8_t> pixels_;
};

std::string describeNodes(const cgh::Scene& scene) {
  std::string names;
  for (const cgh::Node& n : scene.nodes) {
    if (!names.empty()) names += ", ";
    names += n.name.empty() ? std::string("(unnamed)") : n.name;
  }
  return names;
}

std::string millimetres(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%+.2f", metres * 1e3);
  return text;
}

void printKeys(bool autoPath) {
  std::printf("holocast-demo keys (in the control window):\n");
  if (autoPath) {
    std::printf(
        "  --auto: the node follows a fixed path; V  kinoform / reconstruction;  Q, Esc  quit\n");
    return;
  }
  std::printf(
      "  arrows  move in x / y        PageUp, W  nearer the hologram (+z)\n"
      "  left drag  move in x / y     PageDown, S  farther (-z)\n"
      "  R  reset    V  kinoform / reconstruction    Q, Esc  quit\n");
}

int run(const DemoOptions& o) {
  cli::RenderRequest q = cli::makeRequest(o.render, o.scene);
  cli::resolveStreamBackend(q, "the demo");  // auto: a GPU through Vulkan, else the CPU fast path
  const double step = cgh::parseLength(o.step, "--step");
  if (!(step > 0)) throwUsage("--step: must be a positive length, got '" + o.step + "'");
  const double hold = cgh::parseDuration(o.hold, "--hold");
  const double fitDistance = q.placement.fitDistance;
  const double depth = !o.depth.empty() ? cgh::parseLength(o.depth, "--depth")
                                        : (fitDistance > 0 ? fitDistance : 0.15);
  if (!(depth > 0)) throwUsage("--depth: must be a positive length, got '" + o.depth + "'");

  engine::StreamSettings st;
  st.hologram = q.settings;
  const cgh::Fan fan = cgh::makeFan(st.hologram);
  anim::AnimatedSceneOptions sceneOptions;
  sceneOptions.selection = q.animation;
  sceneOptions.placement = q.placement;
  sceneOptions.placement.fitHalfAngle = fan.thetaMax;
  anim::AnimatedScene scene(cgh::importGltf(o.scene), sceneOptions);
  st.t0 = q.timeSeconds;
  st.fps = o.fps;
  st.frames = o.frames > 0 ? uint64_t(o.frames) : 0;
  st.hold = hold;

  int node = -1;
  if (!o.node.empty()) {
    node = scene.findNode(o.node);
    if (node < 0)
      throwUsage("--node: no node named '" + o.node + "' in " + o.scene +
                 " (nodes: " + describeNodes(scene.scene()) + ")");
  } else {
    for (size_t k = 0; k < scene.scene().nodes.size() && node < 0; ++k)
      if (scene.scene().nodes[k].mesh >= 0) node = int(k);
    if (node < 0) throwUsage(o.scene + ": no node with a mesh to move (give --node NAME)");
  }
  const std::string nodeName = scene.scene().nodes[size_t(node)].name;

  std::vector<std::unique_ptr<device::FrameSink>> owned;
  std::vector<device::FrameSink*> sinks;
  const std::vector<std::string> specs =
      o.sinks.empty() ? std::vector<std::string>{"null"} : o.sinks;
  for (const std::string& spec : specs) {
    device::SinkOptions sinkOptions;
    sinkOptions.allowPrimary = o.allowPrimary;
    sinkOptions.validation = cli::validationRequested();
    owned.push_back(device::makeSink(spec, sinkOptions));
    sinks.push_back(owned.back().get());
  }

  device::GlfwSession glfw;  // before the Vulkan context: the display sink's GLFW comes and goes
  std::optional<gpu::VulkanContext> ctx;
  if (q.backend == cli::Backend::Vulkan) {
    ctx.emplace(q.device, cli::validationRequested());
    st.kernel = cli::resolveKernel(q.kernel, *ctx, scene.geometry().triangleCount());
  }
  const std::string deviceName = ctx ? ctx->info().name : std::string("cpu-fast");
  const int width = st.hologram.width, height = st.hologram.height;
  SharedControl control;
  ControlWindow window(previewOf(width, height), control, step, o.autoPath, o.reconstruct);

  std::printf("holocast-demo: %s, node '%s', %dx%d on %s, sinks:", o.scene.c_str(),
              nodeName.c_str(), width, height, deviceName.c_str());
  for (const device::FrameSink* sink : sinks) std::printf(" %s", sink->describe().c_str());
  std::printf("\n");
  printKeys(o.autoPath);
  std::fflush(stdout);

  // The posing thread: the offset of the frame about to be posed.
  auto onControl = [&](anim::AnimatedScene& s, uint64_t frame, double) {
    if (control.quit || gInterrupted) return false;
    glm::dvec3 offset;
    {
      std::lock_guard<std::mutex> lock(control.mutex);
      if (o.autoPath) {
        const size_t corners = sizeof kAutoPath / sizeof kAutoPath[0];
        const int* corner = kAutoPath[(frame / kAutoHold) % corners];
        control.offset = glm::dvec3(corner[0], corner[1], corner[2]) * step;
      }
      offset = control.offset;
      if (offset != control.applied) ++control.moves;
      control.applied = offset;
    }
    s.setNodeOffset(size_t(node), glm::translate(glm::dmat4(1.0), offset));
    return true;
  };

  const bool terminal = cgh::stderrIsTerminal();
  std::vector<uint8_t> image;
  int imageWidth = 0, imageHeight = 0;
  std::optional<uint64_t> lastHash;
  bool lastReconstruction = false;
  auto lastReconstructionTime = Clock::now() - std::chrono::seconds(1);
  auto onFrame = [&](const engine::FrameInfo& info, std::span<const uint8_t> levels) {
    window.poll(!info.computed);
    const bool changed = info.hash != lastHash || window.reconstruction() != lastReconstruction;
    if (!changed) return;
    if (window.reconstruction()) {
      // The reconstruction costs milliseconds: at most five a second (the last one stays up).
      if (lastReconstruction &&
          Clock::now() - lastReconstructionTime < std::chrono::milliseconds(200))
        return;
      image = reconstruct(levels, width, height, st.hologram.pitch, st.hologram.wavelength, depth,
                          imageWidth, imageHeight);
      lastReconstructionTime = Clock::now();
    } else {
      image.assign(levels.begin(), levels.end());
      imageWidth = width;
      imageHeight = height;
    }
    lastHash = info.hash;
    lastReconstruction = window.reconstruction();
    window.draw(image, imageWidth, imageHeight);
  };
  auto onStatus = [&](const engine::FrameInfo& last, const engine::StreamSummary& s) {
    glm::dvec3 offset;
    {
      std::lock_guard<std::mutex> lock(control.mutex);
      offset = control.applied;
    }
    const double fps = s.seconds > 0 ? double(s.frames) / s.seconds : 0.0;
    char title[256];
    std::snprintf(title, sizeof title,
                  "holocast-demo | %.1f fps | stride %d (%d/%d) | %s x %s y %s z %s mm | %s", fps,
                  last.stride, last.accumulated, last.stride * last.stride, nodeName.c_str(),
                  millimetres(offset.x).c_str(), millimetres(offset.y).c_str(),
                  millimetres(offset.z).c_str(),
                  window.reconstruction() ? "reconstruction" : "kinoform");
    window.setTitle(title);
    if (terminal) std::fprintf(stderr, "\r%s   ", title);
  };

  gInterrupted = false;
  auto previous = std::signal(SIGINT, holocastDemoOnInterrupt);
  engine::StreamSummary summary;
  try {
    summary = ctx ? engine::runFrameLoop(scene, *ctx, st, sinks, onFrame, onControl, onStatus, &gInterrupted)
                  : engine::runFrameLoop(scene, st, sinks, onFrame, onControl, onStatus, &gInterrupted);
  } catch (...) {
    std::signal(SIGINT, previous);
    if (terminal) std::fprintf(stderr, "\n");
    throw;
  }
  std::signal(SIGINT, previous);
  if (terminal) std::fprintf(stderr, "\n");
  if (ctx) cli::throwOnValidationMessages(*ctx);

  glm::dvec3 offset;
  uint64_t moves = 0;
  {
    std::lock_guard<std::mutex> lock(control.mutex);
    offset = control.applied;
    moves = control.moves;
  }
  std::printf(
      "holocast-demo: %llu frames in %.2f s (%.2f fps) on %s; '%s' moved %llu times, offset x %s "
      "y %s z %s mm\n",
      static_cast<unsigned long long>(summary.frames), summary.seconds,
      summary.seconds > 0 ? double(summary.frames) / summary.seconds : 0.0,
      summary.device.c_str(), nodeName.c_str(), static_cast<unsigned long long>(moves),
      millimetres(offset.x).c_str(), millimetres(offset.y).c_str(), millimetres(offset.z).c_str());
  if (!summary.stopReason.empty() && !summary.interrupted) {
    std::fflush(stdout);
    std::fprintf(stderr, "holocast-demo: error: %s\n", summary.stopReason.c_str());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace holocast::demo

int main(int argc, char** argv) {
  using namespace holocast;
  demo::DemoOptions o;
  CLI::App app{"holocast-demo: move an object of a scene while its hologram streams to the sinks"};
  app.add_option("scene", o.scene,
                 "Scene file (.gltf or .glb; default: samples/scenes/pyramids.gltf)");
  app.add_option("--node", o.node, "The node to move (default: the first node with a mesh)");
  app.add_option(
      "--sink", o.sinks,
      "display[:MONITOR] | files:DIR | null (default; several: every frame goes to each)");
  app.add_flag("--allow-primary", o.allowPrimary, "Let the display sink cover the primary monitor");
  app.add_option("--step", o.step, "How far one key press moves the node, a length (default 1mm)");
  app.add_option("--frames", o.frames, "Frames to stream (default: until Q, Escape or Ctrl-C)")
      ->check(CLI::Range(1, 100000000));
  app.add_option("--fps", o.fps, "Fixed-step clock at this frame rate (default: the wall clock)")
      ->check(CLI::Range(0.001, 10000.0));
  app.add_flag("--auto", o.autoPath, "Move the node along a fixed path, without input");
  app.add_option("--hold", o.hold,
                 "Keep the last frame on the sinks and the window this long (a duration)");
  app.add_option(
      "--depth", o.depth,
      "Focus of the reconstruction view, a length (default: --fit's distance, else 150mm)");
  app.add_flag("--reconstruct", o.reconstruct, "Start in the reconstruction view (key V toggles)");
  cli::addHologramOptions(&app, o.render);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (auto& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "holocast-demo: error: %s (see holocast-demo --help)\n", what.c_str());
    return 2;
  }
  try {
    if (o.scene.empty()) o.scene = cli::shippedScene("pyramids.gltf");
    return demo::run(o);
  } catch (const Error& e) {
    std::string what = e.what();
    for (auto& c : what)
      if (c == '\n') c = ' ';
    std::fflush(stdout);
    std::fprintf(stderr, "holocast-demo: error: %s\n", what.c_str());
    return e.exitStatus();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "holocast-demo: error: %s\n", e.what());
    return 1;
  }
}
