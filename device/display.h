// The display output: frames on an SLM that is a monitor of this computer,
// through a borderless fullscreen GLFW window on that monitor and a Vulkan swapchain.
//
// Exact bytes: the swapchain format is a UNORM one (B8G8R8A8 or R8G8B8A8, no sRGB encoding),
// its images are written by a buffer-to-image copy (no shader, no blending, no filtering, no
// scaling: the window has the frame's size, which must be the monitor's mode), and a gray level
// g becomes (g, g, g, 255). Whether the display path keeps it so (no gamma ramp, no dithering)
// is the driver's and the SLM's setting; tests read the bytes back from the X server.
// Presentation: FIFO (vsync), one frame in flight; present() returns once the frame is queued.
// A swapchain that has to be rebuilt (out of date) costs the frame (dropped()).
// Faults: the window closed (by the user or the window manager), the monitor unplugged, the
// surface lost, or the display not answering within 2 s: SinkGone, never a hang.
// Monitor choice (DisplaySpec): by name (case-insensitive substring of GLFW's name, e.g. the
// output "HDMI-1" or "DUMMY1"), by index ("#1" or "1", as `holocast info --monitors` numbers
// them), by position ("@1920,0": the monitor whose top-left corner is there) or by resolution
// ("1920x1080": the only monitor of that mode, else ambiguous). Without one: the only monitor that
// is not the primary. The primary monitor is refused unless allowPrimary (it holds the desktop).
// Only one DisplaySink may be open at a time in a process (GLFW's monitor callback is global).
// Thread safety: see device/sink.h (open, poll, close on the thread that runs the loop).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "holocast/device/sink.h"

namespace holocast::device {

struct MonitorInfo {
  int index = 0;
  std::string name;
  int x = 0, y = 0;              // virtual-desktop position of the top-left corner, pixels
  int width = 0, height = 0;     // current video mode
  int refreshHz = 0;
  int widthMm = 0, heightMm = 0; // physical size as reported (0: unknown)
  bool primary = false;
};

// GLFW stays initialised while any GlfwSession lives (the display sink holds one while open; a
// program with its own GLFW windows, like the demo's control window, holds one too, so that the
// sink's close does not terminate GLFW under it). Throws like listMonitors without a display.
class GlfwSession {
 public:
  GlfwSession();
  ~GlfwSession();
  GlfwSession(const GlfwSession&) = delete;
  GlfwSession& operator=(const GlfwSession&) = delete;
};

// The monitors GLFW sees. Throws Error(Device) with one line when there is no display to talk to
// (no DISPLAY / WAYLAND_DISPLAY, or the server refuses).
std::vector<MonitorInfo> listMonitors();

// The monitor a spec picks from `monitors` (rules above). Error(Usage) naming the spec and what
// there is when none or several match, or when it is the primary without allowPrimary.
const MonitorInfo& chooseMonitor(const std::vector<MonitorInfo>& monitors, const std::string& spec,
                                 bool allowPrimary);

struct DisplayOptions {
  std::string monitor;        // the spec after "display:", may be empty
  bool allowPrimary = false;  // --allow-primary
  bool validation = false;    // the Khronos validation layer on the display's Vulkan instance
};

class DisplaySink : public FrameSink {
 public:
  explicit DisplaySink(DisplayOptions options);
  ~DisplaySink() override;
  // Opens the window on the chosen monitor. The frame size must be the monitor's mode
  // (Error(Usage) naming both otherwise).
  void open(int width, int height) override;
  void present(const Frame& frame) override;
  void poll() override;
  void close() override;
  std::string describe() const override;
  uint64_t dropped() const override;

  // The monitor the window is on (after open()).
  const MonitorInfo& monitor() const;

 private:
  struct Impl;
  DisplayOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace holocast::device
